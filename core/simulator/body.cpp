// The body of the simulated Haptic Creature and where its FSRs sit.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "core/simulator/model.hpp"

namespace ta::sim {

const char* regionName(Region r) {
  switch (r) {
    case Region::Head:
      return "head";
    case Region::Neck:
      return "neck";
    case Region::Back:
      return "back";
    case Region::Flanks:
      return "flanks";
    case Region::Rump:
      return "rump";
    case Region::Chest:
      return "chest";
  }
  return "?";
}

SurfacePoint surfacePoint(double u, double phi) {
  u = std::clamp(u, -0.999, 0.999);
  const double r = std::sqrt(1 - u * u);
  const double x3 = kBodyA * u, y3 = kBodyB * r * std::sin(phi), z3 = kBodyC * r * std::cos(phi);
  SurfacePoint p;
  p.x = x3;
  p.y = phi * kUnfoldRadius;
  p.z = kBodyC + z3;
  // Gradient of the ellipsoid implicit function is the outward normal.
  double nx = x3 / (kBodyA * kBodyA), ny = y3 / (kBodyB * kBodyB), nz = z3 / (kBodyC * kBodyC);
  const double n = std::sqrt(nx * nx + ny * ny + nz * nz);
  p.nx = nx / n;
  p.ny = ny / n;
  p.nz = nz / n;
  return p;
}

const std::vector<Patch>& bodyPatches() {
  // Share of the sensors per region follows the patch area roughly; the back gets the most,
  // as on the Haptic Creature where people touch most.
  static const std::vector<Patch> patches = {
      {Region::Head, 0.62, 0.95, -1.8, 1.8},      {Region::Neck, 0.38, 0.62, -1.2, 1.2},
      {Region::Back, -0.55, 0.38, -0.7, 0.7},     {Region::Flanks, -0.55, 0.38, 0.7, 1.75},
      {Region::Flanks, -0.55, 0.38, -1.75, -0.7}, {Region::Rump, -0.95, -0.55, -1.6, 1.6},
      {Region::Chest, 0.0, 0.62, 1.75, 2.6},      {Region::Chest, 0.0, 0.62, -2.6, -1.75},
  };
  return patches;
}

namespace {

// Sensors per patch for a total count: the default 56 is 8 head, 5 neck, 16 back, 12 flanks,
// 7 rump, 8 chest; other totals scale these shares (largest remainder).
std::vector<int> sensorsPerPatch(int total) {
  static const double share[] = {8, 5, 16, 6, 6, 7, 4, 4};
  const size_t n = bodyPatches().size();
  std::vector<int> count(n);
  std::vector<std::pair<double, size_t>> remainder;
  int assigned = 0;
  for (size_t i = 0; i < n; ++i) {
    const double exact = share[i] * total / 56.0;
    count[i] = int(std::floor(exact));
    assigned += count[i];
    remainder.push_back({exact - count[i], i});
  }
  std::stable_sort(remainder.begin(), remainder.end(),
                   [](const auto& a, const auto& b) { return a.first > b.first; });
  for (size_t k = 0; assigned < total; ++k, ++assigned)
    ++count[remainder[k % n].second];
  return count;
}

}  // namespace

Body makeBody(const SimulatorOptions& options) {
  if (options.sensorCount < 1 || options.sensorCount > 4096)
    throw std::invalid_argument("sensorCount must be in 1..4096");
  Body body;
  const auto counts = sensorsPerPatch(options.sensorCount);
  const auto& patches = bodyPatches();
  for (size_t pi = 0; pi < patches.size(); ++pi) {
    const Patch& p = patches[pi];
    const int n = counts[pi];
    if (n == 0) continue;
    // A staggered grid over the patch in the unfolded plane: even spacing, so a hand between
    // sensors reads little (the sparse coverage the paper describes).
    const double lenU = (p.u1 - p.u0) * kBodyA, lenPhi = (p.phi1 - p.phi0) * kUnfoldRadius;
    int cols = std::max(1, int(std::lround(std::sqrt(n * lenU / lenPhi))));
    cols = std::min(cols, n);
    const int rows = (n + cols - 1) / cols;
    int placed = 0;
    for (int r = 0; r < rows && placed < n; ++r) {
      const int inRow = std::min(cols, n - placed);
      for (int c = 0; c < inRow; ++c, ++placed) {
        const double stagger = (rows > 1 && r % 2 == 1) ? 0.25 : 0.0;
        const double fu = (c + 0.5 + stagger) / cols;
        const double fphi = (r + 0.5) / rows;
        const double u = p.u0 + std::clamp(fu, 0.02, 0.98) * (p.u1 - p.u0);
        const double phi = p.phi0 + fphi * (p.phi1 - p.phi0);
        const SurfacePoint sp = surfacePoint(u, phi);
        Sensor s;
        s.x = float(sp.x);
        s.y = float(sp.y);
        s.region = p.region;
        s.nx = float(sp.nx);
        s.ny = float(sp.ny);
        s.nz = float(sp.nz);
        body.sensors.push_back(s);
        PressureChannel ch;
        ch.region = regionName(p.region);
        ch.position = Eigen::Vector3f(float(sp.x), float(sp.y), float(sp.z));
        body.layout.pressure.push_back(ch);
      }
    }
  }
  for (size_t i = 0; i < body.layout.pressure.size(); ++i)
    body.layout.pressure[i].name = "fsr" + std::to_string(i + 1);
  body.layout.hasAccelerometer = options.accelerometer;
  body.layout.pressureFullScale = 1023.0f;

  // Manufacturing spread: which sensors are dead or weak and their preload depend on the seed
  // (each robot is built once per study), never on the thread count.
  Rng rng(deriveSeed(options.seed, kSensorStream));
  const int count = int(body.sensors.size());
  std::vector<int> order(count);
  for (int i = 0; i < count; ++i)
    order[i] = i;
  for (int i = count - 1; i > 0; --i)
    std::swap(order[i], order[rng.below(i + 1)]);
  const int dead = std::clamp(options.deadSensors, 0, count);
  const int weak = std::clamp(options.weakSensors, 0, count - dead);
  for (int k = 0; k < count; ++k) {
    Sensor& s = body.sensors[order[k]];
    if (k < dead)
      s.gain = 0;
    else if (k < dead + weak)
      s.gain = float(rng.uniform(0.3, 0.6));
    else
      s.gain = float(rng.uniform(0.85, 1.15));
  }
  for (Sensor& s : body.sensors)
    s.offset = s.gain > 0 ? float(rng.uniform(0, 6)) : 0.0f;
  return body;
}

}  // namespace ta::sim
