// `touchaffect report --html`: one self-contained page, opened in a real headless Chromium
// (Debian's `chromium`; the tests skip when it is absent). Every figure must lay out with
// something drawn (checked by a script in a copy of the page, which then paints a marker the
// screenshot must show), the screenshot must show the figures' colours, and the page must make no
// request: Chromium runs with a proxy that is a socket of this test, and only the browser's own
// calls to its vendor's services may reach it. On a small simulated study
// and, when present, on HAART (../shared/data/haart); each page under 2 MB.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <mutex>
#include <regex>
#include <string>
#include <thread>

#include "io/atomic_file.hpp"
#include "io/png.hpp"
#include "tests/command_runner.hpp"

namespace {
namespace fs = std::filesystem;
using ta::testing::slurp;

// A TCP socket that counts the connections made to it (Chromium's proxy for every scheme).
class ProxyTrap {
 public:
  ProxyTrap() {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    socklen_t len = sizeof a;
    if (::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 || ::listen(fd_, 16) != 0 ||
        ::getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len) != 0)
      throw std::runtime_error("proxy trap: cannot listen");
    port_ = ntohs(a.sin_port);
    thread_ = std::thread([this] {
      while (!stop_) {
        pollfd p{fd_, POLLIN, 0};
        if (::poll(&p, 1, 100) > 0) {
          const int c = ::accept(fd_, nullptr, nullptr);
          if (c >= 0) {
            char b[256] = {};
            pollfd q{c, POLLIN, 0};
            if (::poll(&q, 1, 500) > 0 && ::read(c, b, sizeof b - 1) > 0) record(b);
            ::close(c);
          }
        }
      }
    });
  }
  ~ProxyTrap() {
    stop_ = true;
    thread_.join();
    ::close(fd_);
  }
  int port() const { return port_; }
  // Requests other than the browser's own calls to its vendor's services (optimisation hints,
  // component updates), which Chromium makes whatever page it shows.
  int pageRequests() const { return pageRequests_; }
  std::string lastPageRequest() const {
    std::lock_guard lock(mutex_);
    return lastPageRequest_;
  }

 private:
  int fd_ = -1, port_ = 0;
  std::atomic<bool> stop_{false};
  void record(const std::string& request) {
    const std::string line = request.substr(0, request.find('\r'));
    static const std::regex browser(
        "^[A-Z]+ (http://)?[a-z0-9.-]*\\.(googleapis|google|gstatic|gvt1)\\.com[:/ ].*");
    if (std::regex_match(line, browser)) return;
    std::lock_guard lock(mutex_);
    ++pageRequests_;
    lastPageRequest_ = line;
  }
  std::atomic<int> pageRequests_{0};
  mutable std::mutex mutex_;
  std::string lastPageRequest_;
  std::thread thread_;
};

bool chromiumAvailable() {
  return std::system("command -v chromium >/dev/null 2>&1") == 0;
}

class HtmlReport : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!ta::testing::touchaffectBuilt()) GTEST_SKIP() << "touchaffect executable not built";
    if (!chromiumAvailable()) GTEST_SKIP() << "chromium not installed";
    dir_ = fs::temp_directory_path() /
           ("ta_html_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (!dir_.empty()) fs::remove_all(dir_);
  }

  // Chromium headless on `page` with every request sent to `trap`; `what` is --dump-dom or
  // --screenshot=PATH. Returns stdout.
  std::string chromium(const fs::path& page, const std::string& what, const ProxyTrap& trap) {
    const std::string proxy = "127.0.0.1:" + std::to_string(trap.port());
    const std::string cmd =
        "timeout 120 chromium --headless --no-sandbox --disable-gpu --no-first-run "
        "--disable-background-networking --disable-component-update --disable-sync "
        "--disable-default-apps --disable-features=OptimizationHints,MediaRouter --hide-scrollbars "
        "--window-size=1200,2400 "
        "--user-data-dir='" +
        (dir_ / "profile").string() + "' --proxy-server=" + proxy +
        " --proxy-bypass-list='<-loopback>' " + what + " 'file://" + page.string() + "' >'" +
        (dir_ / "chromium.out").string() + "' 2>'" + (dir_ / "chromium.err").string() + "'";
    EXPECT_EQ(std::system(cmd.c_str()), 0) << slurp(dir_ / "chromium.err");
    return slurp(dir_ / "chromium.out");
  }

  // The page's checks: opens, every figure renders, nothing requested, the screenshot shows them.
  void checkInChromium(const fs::path& page, int minFigures) {
    const std::string html = slurp(page);
    EXPECT_LT(html.size(), 2u << 20);
    EXPECT_NE(html.find("Content-Security-Policy"), std::string::npos);
    EXPECT_EQ(html.find("<script"), std::string::npos);
    EXPECT_EQ(html.find("src="), std::string::npos);   // no image, script or frame to load
    EXPECT_EQ(html.find("<link"), std::string::npos);  // no stylesheet or font
    const std::regex svgs("<svg ");
    const auto figures =
        std::distance(std::sregex_iterator(html.begin(), html.end(), svgs), std::sregex_iterator());
    EXPECT_GE(figures, minFigures);

    // A copy with a checking script (the page's own policy forbids scripts, so it is lifted:
    // what is checked is the page's content, without the policy's protection). When every
    // figure has laid out with something drawn, the script paints a green bar across the top.
    std::string checked = std::regex_replace(
        html, std::regex("<meta http-equiv=\"Content-Security-Policy\"[^>]*>"), "");
    checked.replace(checked.rfind("</body>"), 7,
                    "<script>const f=[...document.querySelectorAll('svg.figure')];let ok=0;"
                    "f.forEach(s=>{const b=s.getBBox(),r=s.getBoundingClientRect();"
                    "if(b.width>0&&b.height>0&&r.width>0&&r.height>0&&"
                    "s.querySelectorAll('rect,line,polyline,circle,text').length>0)ok++;});"
                    "if(f.length==" +
                        std::to_string(figures) +
                        "&&ok==f.length){"
                        "const d=document.createElement('div');d.style.cssText='position:absolute;"
                        "left:0;top:0;width:100%;height:6px;background:#00ff00';"
                        "document.body.appendChild(d);}</script></body>");
    ta::io::writeFileAtomically((dir_ / "checked.html").string(), checked);
    ProxyTrap trap;
    const fs::path shot = dir_ / "page.png";
    chromium(dir_ / "checked.html", "--screenshot='" + shot.string() + "'", trap);
    EXPECT_EQ(trap.pageRequests(), 0) << "a request: " << trap.lastPageRequest();
    const ta::io::Image im = ta::io::readPng(shot.string());
    ASSERT_GT(im.height, 10);
    const uint8_t* bar = im.pixel(im.width / 2, 2);
    EXPECT_TRUE(bar[0] == 0 && bar[1] == 255 && bar[2] == 0) << "not every figure rendered";
    int64_t coloured = 0;  // pixels of a figure's colours (not white, grey or black text)
    for (int y = 8; y < im.height; ++y)
      for (int x = 0; x < im.width; ++x) {
        const uint8_t* p = im.pixel(x, y);
        if (std::abs(int(p[0]) - int(p[2])) > 40) ++coloured;
      }
    EXPECT_GT(coloured, 3000) << "figures not painted";
  }

  fs::path dir_;
};

TEST_F(HtmlReport, SimulatedStudyOpensInChromiumWithEveryFigureAndNoRequest) {
  const std::string study = (dir_ / "s.h5").string(), page = (dir_ / "report.html").string();
  ASSERT_EQ(
      ta::testing::runTouchaffect("simulate --participants 4 -q -o '" + study + "'", dir_).code, 0);
  const auto r = ta::testing::runTouchaffect(
      "report '" + study + "' --trees 20 --quiet --html '" + page + "'", dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, page + "\n");
  const std::string html = slurp(page);
  for (const char* part : {"Options and seeds", "Fig. 10", "Fig. 11", "Fig. 12", "Per emotion",
                           "Most confused gestures", "--seed 1", "participants=4"})
    EXPECT_NE(html.find(part), std::string::npos) << part;
  checkInChromium(page, 8);
}

TEST_F(HtmlReport, HaartOpensInChromiumWithEveryFigureAndNoRequest) {
  const fs::path haart = fs::path(TOUCHAFFECT_SOURCE_DIR) / ".." / "shared" / "data" / "haart";
  if (!fs::exists(haart)) GTEST_SKIP() << "HAART data absent";
  const std::string page = (dir_ / "haart.html").string();
  const auto r = ta::testing::runTouchaffect(
      "report '" + haart.string() + "' --trees 20 --quiet --html '" + page + "'", dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(slurp(page).find("no emotion labels"), std::string::npos);
  checkInChromium(page, 1);
}

TEST_F(HtmlReport, RefusesToWriteOverItsStudy) {
  const std::string study = (dir_ / "s.h5").string();
  ASSERT_EQ(
      ta::testing::runTouchaffect("simulate --participants 2 -q -o '" + study + "'", dir_).code, 0);
  const auto before = slurp(study);
  const auto r = ta::testing::runTouchaffect("report '" + study + "' --html '" + study + "'", dir_);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("--html"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(study), before);
}

}  // namespace
