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

}  // namespace ta::views
