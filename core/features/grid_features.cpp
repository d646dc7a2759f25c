#include "core/features/grid_features.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <numeric>
#include <unsupported/Eigen/FFT>

namespace ta {
namespace {

// Contact events are found on the baseline-removed frame sum, relative to its largest value.
constexpr float kEventLevels[2] = {0.2f, 0.5f};
// Band edges (Hz) for the relative spectral power of the frame sum and of the flux.
constexpr double kBands[7] = {0.1, 1, 2, 4, 8, 14, 1e9};
constexpr int kBandCount = 6;
constexpr int kActiveTaxels = 10;  // taxels whose rhythm is measured (largest dynamic variance)
constexpr double kMaxAcfLagSeconds = 2.0;
constexpr double kStationarityWindowSeconds = 2.0;

const char* const kSeries[] = {"sum",   "area", "max",    "cx", "cy",
                               "speed", "flux", "spread", "vx", "vy"};
constexpr int kSeriesCount = 10;
const char* const kSignalKinds[8] = {"mean", "median", "var",      "min",
                                     "max",  "tv",     "fft_peak", "fft_peak_hz"};

const char* const kScalarNames[] = {
    // taxel statistics and location (mean-pressure centroid)
    "taxel_var_max", "taxel_var_top3", "taxel_var_mean", "taxel_tv_max", "taxel_tv_mean",
    "taxels_active", "taxels_touched", "loc_cx", "loc_cy",
    // relative band power of the frame sum and of the flux
    "sum_band_0_1hz", "sum_band_1_2hz", "sum_band_2_4hz", "sum_band_4_8hz", "sum_band_8_14hz",
    "sum_band_14hz_up", "flux_band_0_1hz", "flux_band_1_2hz", "flux_band_2_4hz", "flux_band_4_8hz",
    "flux_band_8_14hz", "flux_band_14hz_up",
    // level-free shape of the frame sum
    "sum_cv", "sum_tv_rel",
    // contact rhythm on the baseline-removed sum at 20% and 50% of its peak
    "events20_rate_hz", "events20_duty", "events20_duration_s", "events50_rate_hz", "events50_duty",
    "events50_duration_s",
    // spectral centroid and first autocorrelation peak of the dynamic sum and of the flux
    "dsum_spec_centroid_hz", "dsum_acf_lag_s", "dsum_acf_peak", "flux_spec_centroid_hz",
    "flux_acf_lag_s", "flux_acf_peak",
    // rhythm of the most active taxels
    "taxel_peak_hz_median", "taxel_spec_centroid_hz", "taxel_tv_rel",
    // footprint of the moving contact while touched
    "path_range_x", "path_range_y", "path_sd_x", "path_sd_y", "path_speed", "path_xy_corr",
    "dyn_taxels_30pct", "dyn_taxels_10", "dyn_taxels_30", "dyn_area_mean", "dyn_area_median",
    "dyn_area_sd", "dyn_pressure_per_taxel", "dsum_max", "dsum_p90", "window_sd_cv"};
constexpr int kScalarCount = int(sizeof(kScalarNames) / sizeof(kScalarNames[0]));

struct Scratch {
  std::vector<float> series[kSeriesCount];
  std::vector<float> base, dyn, dsum, flux, tmp;
  std::vector<double> power;
  std::vector<float> in;
  std::vector<std::complex<float>> spectrum;
  Eigen::FFT<float> fft;
};

double mean(const std::vector<float>& v) {
  return v.empty() ? 0.0 : std::accumulate(v.begin(), v.end(), 0.0) / double(v.size());
}
double sd(const std::vector<float>& v) {
  if (v.size() < 2) return 0.0;
  const double m = mean(v);
  double s = 0;
  for (float x : v)
    s += (x - m) * (x - m);
  return std::sqrt(s / double(v.size() - 1));
}
double percentile(std::vector<float> v, double q) {  // nearest-rank on a copy
  if (v.empty()) return 0.0;
  const size_t k = std::min(v.size() - 1, size_t(q * double(v.size() - 1) + 0.5));
  std::nth_element(v.begin(), v.begin() + long(k), v.end());
  return v[k];
}
float safe(double x) {
  return std::isfinite(x) ? float(x) : 0.0f;
}

// One-sided power spectrum |X[k]|^2 of the mean-removed signal, k = 0..T/2.
void powerSpectrum(const std::vector<float>& x, Scratch& s) {
  const size_t n = x.size();
  s.power.assign(n / 2 + 1, 0.0);
  if (n < 2) return;
  const double m = mean(x);
  s.in.resize(n);
  for (size_t i = 0; i < n; ++i)
    s.in[i] = float(x[i] - m);
  s.fft.fwd(s.spectrum, s.in);
  for (size_t k = 0; k <= n / 2 && k < s.spectrum.size(); ++k)
    s.power[k] = std::norm(s.spectrum[k]);
}

double spectralCentroid(const std::vector<double>& power, size_t n, double rate) {
  double num = 0, den = 0;
  for (size_t k = 1; k < power.size(); ++k) {
    num += power[k] * double(k) * rate / double(n);
    den += power[k];
  }
  return den > 0 ? num / den : 0.0;
}

// Lag (s) and height of the first local maximum of the normalised autocorrelation, lags up to
// kMaxAcfLagSeconds: a regular rhythm (pat, rub) gives a clear early peak.
std::pair<double, double> firstAcfPeak(const std::vector<float>& x, double rate) {
  const size_t n = x.size();
  const size_t maxLag = std::min(n / 2, size_t(kMaxAcfLagSeconds * rate));
  if (maxLag < 3) return {0.0, 0.0};
  const double m = mean(x);
  double c0 = 0;
  for (float v : x)
    c0 += (v - m) * (v - m);
  if (!(c0 > 0)) return {0.0, 0.0};
  std::vector<double> ac(maxLag + 1, 0.0);
  for (size_t lag = 0; lag <= maxLag; ++lag) {
    double c = 0;
    for (size_t t = lag; t < n; ++t)
      c += (x[t] - m) * (x[t - lag] - m);
    ac[lag] = c / c0;
  }
  for (size_t lag = 1; lag + 1 <= maxLag; ++lag)
    if (ac[lag] > ac[lag - 1] && ac[lag] >= ac[lag + 1]) return {double(lag) / rate, ac[lag]};
  return {0.0, 0.0};
}

}  // namespace

GridShape gridShapeOf(const Study& study) {
  if (study.layout.isGrid()) return {study.layout.gridRows, study.layout.gridCols};
  return {1, std::max(1, study.layout.channelCount())};
}

int gridFeatureCount(const Study&, const FeatureOptions&) {
  return kSeriesCount * 8 + kScalarCount;
}

std::vector<std::string> gridFeatureNames(const Study&, const FeatureOptions&) {
  std::vector<std::string> names;
  for (const char* s : kSeries)
    for (const char* k : kSignalKinds)
      names.push_back(std::string("grid_") + s + "_" + k);
  for (const char* s : kScalarNames)
    names.push_back(std::string("grid_") + s);
  return names;
}

namespace {

// One trial's grid features, step by step: the steps after `frameSeries` append their
// features at `o`, in the order of kScalarNames.
struct GridTrialFeatures {
  const float* p;  // row-major: frame t is p[t * C .. t * C + C)
  int64_t T, C;
  double rate;
  GridShape shape;
  const FeatureOptions& options;
  Scratch& s;
  float* o;
  double dmax = 0;  // the largest value of the dynamic sum

  float colOf(int64_t c) const { return float(c % shape.cols); }
  float rowOf(int64_t c) const { return float(c / shape.cols); }

  // Per-taxel baseline: the 10th percentile over time. Subtracting it leaves the part of the
  // pressure that changes (the gesture's dynamics), independent of the cover's resting weight.
  void removeBaseline() {
    s.base.resize(size_t(C));
    s.tmp.resize(size_t(T));
    for (int64_t c = 0; c < C; ++c) {
      for (int64_t t = 0; t < T; ++t)
        s.tmp[size_t(t)] = p[t * C + c];
      s.base[size_t(c)] = float(percentile(s.tmp, 0.10));
    }
    s.dyn.resize(size_t(T * C));
    for (int64_t t = 0; t < T; ++t)
      for (int64_t c = 0; c < C; ++c)
        s.dyn[size_t(t * C + c)] = std::max(0.0f, p[t * C + c] - s.base[size_t(c)]);
  }

  // Per-frame series.
  void frameSeries() {
    for (auto& v : s.series)
      v.assign(size_t(T), 0.0f);
    s.dsum.assign(size_t(T), 0.0f);
    s.flux.assign(size_t(T), 0.0f);
    float lastCx = float(shape.cols - 1) / 2, lastCy = float(shape.rows - 1) / 2;
    for (int64_t t = 0; t < T; ++t) {
      const float* f = p + t * C;
      double sum = 0, wx = 0, wy = 0, maxv = 0, dsum = 0;
      int area = 0;
      for (int64_t c = 0; c < C; ++c) {
        const double w = std::max(0.0f, f[c]);
        sum += f[c];
        wx += w * colOf(c);
        wy += w * rowOf(c);
        maxv = std::max(maxv, double(f[c]));
        area += f[c] > kContactThreshold;
        dsum += s.dyn[size_t(t * C + c)];
      }
      double wsum = 0;
      for (int64_t c = 0; c < C; ++c)
        wsum += std::max(0.0f, f[c]);
      // With no pressure the centroid is undefined: hold the last one so motion stays 0.
      const float cx = wsum > 0 ? float(wx / wsum) : lastCx;
      const float cy = wsum > 0 ? float(wy / wsum) : lastCy;
      double spread = 0;
      if (wsum > 0) {
        for (int64_t c = 0; c < C; ++c) {
          const double w = std::max(0.0f, f[c]);
          spread += w * ((colOf(c) - cx) * (colOf(c) - cx) + (rowOf(c) - cy) * (rowOf(c) - cy));
        }
        spread = std::sqrt(spread / wsum);
      }
      double flux = 0;
      if (t > 0)
        for (int64_t c = 0; c < C; ++c)
          flux += std::fabs(f[c] - f[c - C]);
      const float vx = t > 0 ? float((cx - lastCx) * rate) : 0.0f;
      const float vy = t > 0 ? float((cy - lastCy) * rate) : 0.0f;
      const size_t i = size_t(t);
      s.series[0][i] = float(sum);
      s.series[1][i] = float(area);
      s.series[2][i] = float(maxv);
      s.series[3][i] = cx;
      s.series[4][i] = cy;
      s.series[5][i] = std::hypot(vx, vy);
      s.series[6][i] = float(flux);
      s.series[7][i] = float(spread);
      s.series[8][i] = vx;
      s.series[9][i] = vy;
      s.dsum[i] = float(dsum);
      s.flux[i] = float(flux);
      lastCx = cx;
      lastCy = cy;
    }
  }

  void seriesFeatures() {
    for (int k = 0; k < kSeriesCount; ++k) {
      const auto f = signalFeatures(s.series[k].data(), T, 1, rate, options);
      o = std::copy(f.begin(), f.end(), o);
    }
  }

  // Taxel statistics and location.
  void taxelStatistics() {
    std::vector<double> var(static_cast<size_t>(C)), tv(var), meanP(var), maxP(var);
    for (int64_t c = 0; c < C; ++c) {
      double m = 0, mx = -1e30;
      for (int64_t t = 0; t < T; ++t) {
        m += p[t * C + c];
        mx = std::max(mx, double(p[t * C + c]));
      }
      m /= double(T);
      double v = 0, d = 0;
      for (int64_t t = 0; t < T; ++t) {
        v += (p[t * C + c] - m) * (p[t * C + c] - m);
        if (t > 0) d += std::fabs(p[t * C + c] - p[(t - 1) * C + c]);
      }
      var[size_t(c)] = T > 1 ? v / double(T - 1) : 0.0;
      tv[size_t(c)] = d;
      meanP[size_t(c)] = m;
      maxP[size_t(c)] = mx;
    }
    std::vector<double> sortedVar = var;
    std::sort(sortedVar.begin(), sortedVar.end(), std::greater<>());
    const size_t top3 = std::min<size_t>(3, sortedVar.size());
    *o++ = safe(sortedVar[0]);
    *o++ = safe(std::accumulate(sortedVar.begin(), sortedVar.begin() + long(top3), 0.0) /
                double(top3));
    *o++ = safe(std::accumulate(var.begin(), var.end(), 0.0) / double(C));
    *o++ = safe(*std::max_element(tv.begin(), tv.end()));
    *o++ = safe(std::accumulate(tv.begin(), tv.end(), 0.0) / double(C));
    *o++ = float(
        std::count_if(meanP.begin(), meanP.end(), [](double m) { return m > kContactThreshold; }));
    *o++ = float(
        std::count_if(maxP.begin(), maxP.end(), [](double m) { return m > kContactThreshold; }));
    {
      double w = 0, x = 0, y = 0;
      for (int64_t c = 0; c < C; ++c) {
        const double m = std::max(0.0, meanP[size_t(c)]);
        w += m;
        x += m * colOf(c);
        y += m * rowOf(c);
      }
      *o++ = w > 0 ? float(x / w) : float(shape.cols - 1) / 2;
      *o++ = w > 0 ? float(y / w) : float(shape.rows - 1) / 2;
    }
  }

  // Relative band power.
  void bandPower() {
    for (const std::vector<float>* x : {&s.series[0], &s.flux}) {
      powerSpectrum(*x, s);
      double total = 0;
      for (size_t k = 1; k < s.power.size(); ++k)
        total += s.power[k];
      for (int b = 0; b < kBandCount; ++b) {
        double e = 0;
        for (size_t k = 1; k < s.power.size(); ++k) {
          const double hz = double(k) * rate / double(T);
          if (hz >= kBands[b] && hz < kBands[b + 1]) e += s.power[k];
        }
        *o++ = total > 0 ? float(e / total) : 0.0f;
      }
    }
  }

  // Level-free shape of the frame sum.
  void sumShape() {
    const double m = mean(s.series[0]);
    const double tvSum = std::accumulate(s.series[0].begin(), s.series[0].end(), 0.0,
                                         [prev = s.series[0][0]](double acc, float v) mutable {
                                           const double d = std::fabs(v - prev);
                                           prev = v;
                                           return acc + d;
                                         });
    *o++ = m > 0 ? safe(sd(s.series[0]) / m) : 0.0f;
    *o++ = m > 0 ? safe(tvSum / (m * double(T))) : 0.0f;
  }

  // Contact events: onsets of the dynamic sum above a fraction of its peak.
  void contactEvents() {
    for (float level : kEventLevels) {
      const double th = level * dmax;
      int onsets = 0;
      int64_t on = 0;
      for (int64_t t = 0; t < T; ++t) {
        const bool now = dmax > 0 && s.dsum[size_t(t)] > th;
        on += now;
        if (now && t > 0 && !(s.dsum[size_t(t - 1)] > th)) ++onsets;
      }
      const double seconds = double(T) / rate;
      *o++ = float(onsets / seconds);
      *o++ = float(double(on) / double(T));
      *o++ = float(double(on) / rate / std::max(1, onsets));
    }
  }

  // Spectral centroid and autocorrelation rhythm.
  void spectralRhythm() {
    for (const std::vector<float>* x : {&s.dsum, &s.flux}) {
      powerSpectrum(*x, s);
      *o++ = safe(spectralCentroid(s.power, size_t(T), rate));
      const auto [lag, peak] = firstAcfPeak(*x, rate);
      *o++ = float(lag);
      *o++ = float(peak);
    }
  }

  // Rhythm of the most active taxels (largest variance of the dynamic part).
  void activeTaxelRhythm() {
    std::vector<std::pair<double, int64_t>> order;
    for (int64_t c = 0; c < C; ++c) {
      double m = 0, v = 0;
      for (int64_t t = 0; t < T; ++t)
        m += s.dyn[size_t(t * C + c)];
      m /= double(T);
      for (int64_t t = 0; t < T; ++t)
        v += (s.dyn[size_t(t * C + c)] - m) * (s.dyn[size_t(t * C + c)] - m);
      order.push_back({-v, c});  // ties: lower channel first
    }
    std::sort(order.begin(), order.end());
    const int count = int(std::min<int64_t>(kActiveTaxels, C));
    std::vector<float> peaks, centroids, tvRel, x(static_cast<size_t>(T));
    for (int i = 0; i < count; ++i) {
      const int64_t c = order[size_t(i)].second;
      double m = 0, d = 0;
      for (int64_t t = 0; t < T; ++t) {
        x[size_t(t)] = s.dyn[size_t(t * C + c)];
        m += x[size_t(t)];
        if (t > 0) d += std::fabs(x[size_t(t)] - x[size_t(t - 1)]);
      }
      powerSpectrum(x, s);
      size_t best = 0;
      for (size_t k = 1; k < s.power.size(); ++k)
        if (s.power[k] > (best ? s.power[best] : 0.0)) best = k;
      peaks.push_back(float(double(best) * rate / double(T)));
      centroids.push_back(float(spectralCentroid(s.power, size_t(T), rate)));
      tvRel.push_back(m > 0 ? float(d / m) : 0.0f);  // d / (mean * T) * T: per-frame relative
    }
    *o++ = safe(percentile(peaks, 0.5));
    *o++ = safe(mean(centroids));
    *o++ = safe(mean(tvRel) / double(T));
  }

  // Footprint of the moving contact: the dynamic centroid while the dynamic sum is high.
  void contactFootprint() {
    std::vector<float> xs, ys;
    for (int64_t t = 0; t < T; ++t) {
      if (!(dmax > 0 && s.dsum[size_t(t)] > kEventLevels[0] * dmax)) continue;
      double w = 0, x = 0, y = 0;
      for (int64_t c = 0; c < C; ++c) {
        const double d = s.dyn[size_t(t * C + c)];
        w += d;
        x += d * colOf(c);
        y += d * rowOf(c);
      }
      xs.push_back(float(x / w));
      ys.push_back(float(y / w));
    }
    if (xs.size() > 2) {
      const auto [xmin, xmax] = std::minmax_element(xs.begin(), xs.end());
      const auto [ymin, ymax] = std::minmax_element(ys.begin(), ys.end());
      double path = 0;
      for (size_t i = 1; i < xs.size(); ++i)
        path += std::hypot(xs[i] - xs[i - 1], ys[i] - ys[i - 1]);
      const double sx = sd(xs), sy = sd(ys);
      double cov = 0;
      const double mx = mean(xs), my = mean(ys);
      for (size_t i = 0; i < xs.size(); ++i)
        cov += (xs[i] - mx) * (ys[i] - my);
      cov /= double(xs.size() - 1);
      *o++ = *xmax - *xmin;
      *o++ = *ymax - *ymin;
      *o++ = float(sx);
      *o++ = float(sy);
      *o++ = float(path / (double(xs.size()) / rate));
      *o++ = sx > 0 && sy > 0 ? safe(cov / (sx * sy)) : 0.0f;
    } else {
      o += 6;
    }
  }

  // Taxels whose dynamic part peaks above 30% of the largest, above 10 and above 30.
  void dynamicTaxelCounts() {
    std::vector<float> dynMax(static_cast<size_t>(C), 0.0f);
    for (int64_t t = 0; t < T; ++t)
      for (int64_t c = 0; c < C; ++c)
        dynMax[size_t(c)] = std::max(dynMax[size_t(c)], s.dyn[size_t(t * C + c)]);
    const float peak = *std::max_element(dynMax.begin(), dynMax.end());
    *o++ = float(
        std::count_if(dynMax.begin(), dynMax.end(), [&](float v) { return v > 0.3f * peak; }));
    *o++ = float(std::count_if(dynMax.begin(), dynMax.end(), [](float v) { return v > 10.0f; }));
    *o++ = float(std::count_if(dynMax.begin(), dynMax.end(), [](float v) { return v > 30.0f; }));
  }

  // Dynamic area per frame: taxels above 30% of that frame's largest dynamic value (+1).
  void dynamicArea() {
    std::vector<float> area(static_cast<size_t>(T)), perTaxel(area);
    for (int64_t t = 0; t < T; ++t) {
      float frameMax = 0;
      for (int64_t c = 0; c < C; ++c)
        frameMax = std::max(frameMax, s.dyn[size_t(t * C + c)]);
      int a = 0;
      for (int64_t c = 0; c < C; ++c)
        a += s.dyn[size_t(t * C + c)] > 0.3f * frameMax + 1.0f;
      area[size_t(t)] = float(a);
      perTaxel[size_t(t)] = s.dsum[size_t(t)] / float(std::max(a, 1));
    }
    *o++ = float(mean(area));
    *o++ = float(percentile(area, 0.5));
    *o++ = float(sd(area));
    *o++ = float(mean(perTaxel));
    *o++ = float(dmax);
    *o++ = float(percentile(s.dsum, 0.9));
  }

  // Stationarity: how much the dynamic sum's spread varies between 2-s windows.
  void stationarity() {
    const int64_t w = std::max<int64_t>(2, int64_t(kStationarityWindowSeconds * rate));
    std::vector<float> sds;
    for (int64_t start = 0; start + w <= T; start += w)
      sds.push_back(
          float(sd(std::vector<float>(s.dsum.begin() + start, s.dsum.begin() + start + w))));
    const double m = mean(sds);
    *o++ = sds.size() > 1 && m > 0 ? safe(sd(sds) / m) : 0.0f;
  }
};

}  // namespace

void appendGridFeatures(const Trial& trial, const Study& study, const FeatureOptions& options,
                        float* out) {
  thread_local Scratch s;
  const GridShape shape = gridShapeOf(study);
  const int64_t T = trial.pressure.rows();
  const int64_t C = trial.pressure.cols();
  const double rate = trial.sampleRate > 0 ? trial.sampleRate : 1.0;
  std::fill(out, out + gridFeatureCount(study, options), 0.0f);
  if (T == 0 || C == 0) return;
  GridTrialFeatures g{trial.pressure.data(), T, C, rate, shape, options, s, out};
  g.removeBaseline();
  g.frameSeries();
  g.seriesFeatures();
  g.taxelStatistics();
  g.bandPower();
  g.sumShape();
  g.dmax = *std::max_element(s.dsum.begin(), s.dsum.end());
  g.contactEvents();
  g.spectralRhythm();
  g.activeTaxelRhythm();
  g.contactFootprint();
  g.dynamicTaxelCounts();
  g.dynamicArea();
  g.stationarity();
}

}  // namespace ta
