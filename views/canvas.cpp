#include "views/canvas.hpp"

#include <cmath>

namespace ta::views {

void Canvas::textCentred(Point centre, Colour c, const std::string& s, FontRole font) {
  const Point size = textSize(s, font);
  text({std::floor(centre.x - size.x / 2), std::floor(centre.y - size.y / 2)}, c, s, font);
}

float Canvas::layoutWidth(const std::string& s) const {
  return std::floor(textSize(s).x + 0.99999f);
}

std::string Canvas::fitted(const std::string& s, float width, FontRole font) const {
  if (textSize(s, font).x <= width) return s;
  for (size_t n = s.size(); n-- > 1;) {
    if ((s[n] & 0xC0) == 0x80) continue;  // not inside a UTF-8 character
    const std::string shorter = s.substr(0, n) + "...";
    if (textSize(shorter, font).x <= width) return shorter;
  }
  return "...";
}

}  // namespace ta::views
