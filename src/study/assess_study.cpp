#include "railvib/study/assess_study.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <chrono>
#include <mutex>
#include <set>

#include "railvib/core/error.hpp"
#include "railvib/assessment/ns8176.hpp"
#include "railvib/io/atomic_file.hpp"
#include "railvib/optimisation/sensitivity.hpp"

namespace railvib::study {
namespace {

using io::CsvNumber;
using io::CsvTable;

std::string Join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ";") + x;
  return s;
}
std::vector<std::string> Split(const std::string& s) {
  std::vector<std::string> out;
  if (s.empty()) return out;
  std::size_t pos = 0;
  while (true) {
    const auto next = s.find(';', pos);
    out.push_back(s.substr(pos, next == std::string::npos ? std::string::npos : next - pos));
    if (next == std::string::npos) break;
    pos = next + 1;
  }
  return out;
}
std::string JoinNumbers(const std::vector<double>& v) {
  std::vector<std::string> t;
  for (double x : v) t.push_back(CsvNumber(x));
  return Join(t);
}
std::string JoinInts(const std::vector<int>& v) {
  std::vector<std::string> t;
  for (int x : v) t.push_back(std::to_string(x));
  return Join(t);
}

// Column names of a criterion's cells in samples.csv.
std::string CritUnit(const StudyInfo& info, std::size_t c) { return info.criteria_in_vdb[c] ? "vdb" : "m_per_s"; }
std::string CritValueColumn(const StudyInfo& info, std::size_t c) {
  return info.criteria[c] + ":value_" + CritUnit(info, c);
}
std::string CritLimitColumn(const StudyInfo& info, std::size_t c) {
  return info.criteria[c] + ":limit_" + CritUnit(info, c);
}
std::string CritExceededColumn(const StudyInfo& info, std::size_t c) { return info.criteria[c] + ":exceeded"; }

// A number, or an empty cell for NaN (no value).
CsvTable::Cell OrEmpty(double v) { return std::isfinite(v) ? CsvTable::Cell{v} : CsvTable::Cell{std::string()}; }
double NumberOrNan(const io::CsvData& d, std::size_t row, std::size_t col) {
  return d.rows[row][col].empty() ? std::numeric_limits<double>::quiet_NaN() : d.Number(row, col);
}

// Seeds are categories, not magnitudes: not regressed on.
bool Rankable(const std::string& input) { return input != "unevenness:seed"; }

}  // namespace

const std::vector<MetricDef>& StudyMetrics() {
  static const std::vector<MetricDef> m{
      {"ppv", "ppv_m_per_s", "m/s", true},
      {"ppv_per_axle_load", "ppv_per_axle_load_m_per_s_per_n", "m/s/N", true},
      {"v_w_max", "v_w_max_m_per_s", "m/s", true},
      {"kb_fmax", "kb_fmax_m_per_s", "m/s", true},
      {"l_v", "l_v_vdb", "VdB", false},
  };
  return m;
}

std::vector<const SampleRow*> RowsAt(const std::vector<SampleRow>& rows, double distance) {
  std::vector<const SampleRow*> out;
  for (const auto& r : rows)
    if (r.distance == distance) out.push_back(&r);
  std::sort(out.begin(), out.end(), [](const SampleRow* a, const SampleRow* b) { return a->sample < b->sample; });
  return out;
}

namespace {

// The per-sample value of a criterion: NS 8176's v_w,max of the one passage (v_w,95 over
// the samples is the study's statistical maximum), DIN 4150-2's KB_FTr.
const char* CriterionMetric(assessment::Standard s) {
  switch (s) {
    case assessment::Standard::kNs8176: return "v_w_max";
    case assessment::Standard::kDin41502: return "KB_FTr";
    case assessment::Standard::kDin41503: return "PPV";
    case assessment::Standard::kFta: return "L_v";
  }
  return "?";
}

}  // namespace

io::UncertaintySpec StudyInputs(const io::StudyBase& base, const std::string& uncertainty, bool preset_sections) {
  std::vector<io::UncertaintySpec> parts;
  if (preset_sections) {
    parts.push_back(io::ParsePresetUncertainty(base.site.text, base.site.display, io::PresetKind::kSite));
    parts.push_back(io::ParsePresetUncertainty(base.vehicle.text, base.vehicle.display, io::PresetKind::kVehicle));
  }
  if (!uncertainty.empty()) parts.push_back(io::LoadUncertainty(uncertainty));
  io::UncertaintySpec spec = io::MergeUncertainty(parts);
  if (spec.inputs.empty()) {
    std::string names;
    for (const auto& n : io::BuiltinUncertaintyNames()) names += (names.empty() ? "" : ", ") + n;
    throw ConfigError("no uncertain inputs: give --uncertainty NAME|FILE (built-in: " + names +
                      "), a --site or --vehicle preset with an [uncertainty] section" +
                      (preset_sections ? "" : " (ignored: --no-preset-uncertainty)") + ", or --combine DIR,...");
  }
  return spec;
}

namespace {

// The first-order probes (the whole study, or shard 0 of a sharded one): every input at
// its mean (a discrete input at its median, a seed at --seed), then each continuous input
// in turn at mean e^{+h} and mean e^{-h} (assess_study.hpp ElasticityRow).
struct ProbePlan {
  double step{optimisation::kDefaultSensitivityStep};  ///< h in ln x
  std::vector<assessment::DistributionMoments> moments;  ///< per input
  std::vector<double> centre;                           ///< per input: its value in every probe but its own
  std::vector<std::string> no_elasticity;               ///< per input: why it has none (empty: it has one)
  std::vector<std::size_t> probed;                      ///< the inputs with an elasticity, in order
};

ProbePlan PlanProbes(const io::UncertaintySpec& spec, const io::StudyBase& base) {
  ProbePlan p;
  const std::size_t n = spec.inputs.size();
  p.moments.resize(n);
  p.centre.resize(n);
  p.no_elasticity.resize(n);
  for (std::size_t j = 0; j < n; ++j) {
    const auto& in = spec.inputs[j];
    p.moments[j] = assessment::Moments(in.distribution);
    const auto kind = in.distribution.kind;
    if (in.target == io::InputTarget::kSeed) {
      p.centre[j] = static_cast<double>(base.seed);
      p.no_elasticity[j] = "a seed: no elasticity (the probes use --seed)";
    } else if (kind == assessment::DistributionKind::kDiscrete || kind == assessment::DistributionKind::kUniformInteger) {
      p.centre[j] = assessment::Quantile(in.distribution, 0.5);
      p.no_elasticity[j] = "a discrete input: no elasticity (the probes use its median)";
    } else if (p.moments[j].mean == 0.0) {
      p.centre[j] = 0.0;
      p.no_elasticity[j] = "mean 0: no elasticity in ln x";
    } else {
      p.centre[j] = p.moments[j].mean;
      p.probed.push_back(j);
    }
  }
  return p;
}

// The probes' input values: the centre, then + and - for each probed input.
std::vector<std::vector<double>> ProbeValues(const ProbePlan& p) {
  std::vector<std::vector<double>> out{p.centre};
  for (std::size_t j : p.probed)
    for (double sign : {1.0, -1.0}) {
      out.push_back(p.centre);
      out.back()[j] *= std::exp(sign * p.step);
    }
  return out;
}

// The elasticities of every fixed metric at every receiver; metrics[probe][distance][metric].
StudyElasticities ProbeElasticities(const ProbePlan& p, const io::UncertaintySpec& spec,
                                    const std::vector<double>& distances,
                                    const std::vector<std::vector<std::vector<double>>>& metrics) {
  StudyElasticities el;
  el.present = true;
  el.step = p.step;
  const auto& defs = StudyMetrics();
  for (std::size_t d = 0; d < distances.size(); ++d)
    for (std::size_t m = 0; m < defs.size(); ++m) {
      // L_v = 20 log10(v_rms / v_ref): the elasticity of v_rms, 10^(L_v / 20) up to a constant.
      auto y = [&](std::size_t probe) {
        const double v = metrics[probe][d][m];
        return defs[m].logarithmic ? v : std::pow(10.0, v / 20.0);
      };
      for (std::size_t j = 0; j < spec.inputs.size(); ++j) {
        ElasticityRow er;
        er.distance = distances[d];
        er.metric = defs[m].name;
        er.input = spec.inputs[j].key;
        er.input_mean = p.moments[j].mean;
        er.input_sd = p.moments[j].std_dev;
        er.value_at_mean = metrics[0][d][m];
        er.elasticity = std::numeric_limits<double>::quiet_NaN();
        er.note = p.no_elasticity[j];
        const auto at = std::find(p.probed.begin(), p.probed.end(), j);
        if (at != p.probed.end()) {
          const std::size_t probe = 1 + 2 * static_cast<std::size_t>(at - p.probed.begin());
          er.elasticity = assessment::CentralElasticity(y(probe), y(probe + 1), p.step);
          if (!std::isfinite(er.elasticity)) er.note = "the metric is not positive at a probe: no elasticity";
        }
        el.rows.push_back(std::move(er));
      }
    }
  return el;
}

// The fixed metrics of one receiver (StudyMetrics() order).
std::vector<double> ReceiverMetrics(const screening::ReceiverResult& rr, double dt) {
  return {rr.indicators.ppv, rr.ppv_per_axle_load, assessment::MaxWeightedVelocity(rr.velocity, dt),
          rr.indicators.kb_fmax, rr.indicators.vdb};
}

// One sample's row at one receiver: its metrics and each criterion's value and verdict.
void FillRow(SampleRow& row, const AssessmentPlan& plan, const screening::ReceiverResult& rr, double dt) {
  row.metrics = ReceiverMetrics(rr, dt);
  if (plan.empty()) return;
  const ReceiverAssessment a = AssessReceiver(plan, kPathScreening, rr.distance, rr.velocity, dt, rr.indicators,
                                              {row.metrics[2]});
  for (const auto& c : a.results) {
    // DIN 4150-2: the verdict is the standard's (KB_Fmax against A_u, A_o, then KB_FTr
    // against A_r); the value summarised is KB_FTr against A_r in every sample.
    const bool din2 = c.standard == assessment::Standard::kDin41502;
    row.crit_value.push_back(din2 ? c.kb_ftr : c.value);
    row.crit_limit.push_back(din2 ? c.din_limits.mean : c.limit);
    row.crit_exceeded.push_back(c.pass ? 0 : 1);
  }
}

StudyInfo DescribeStudy(const StudyRequest& q, const std::string& vehicle, const std::string& site) {
  StudyInfo info;
  info.uncertainty = q.spec.display;
  info.vehicle = vehicle;
  info.site = site;
  info.overrides = OverridesText(q.base.set_vehicle, q.base.set_site);
  info.screening = q.screening_text;
  info.excitation = q.excitation_name;
  info.method = assessment::SamplingMethodName(q.method);
  info.samples_total = q.samples;
  info.sample_seed = q.sample_seed;
  info.speed = q.speed;
  info.distances = q.distances;
  for (const auto& in : q.spec.inputs) info.inputs.push_back(in.key);
  for (const auto& s : q.plan.specs) {
    info.criteria.push_back(s.text);
    info.criteria_standard.push_back(assessment::StandardName(s.standard));
    info.criteria_metric.push_back(CriterionMetric(s.standard));
    info.criteria_in_vdb.push_back(s.standard == assessment::Standard::kFta ? 1 : 0);
  }
  info.shard = q.shard_text;
  return info;
}

// The run's setup: the screening's settings, speed, receivers and excitation, the workers,
// the soil scale's reference density; the base case checked as the screening checks it.
optimisation::UncertaintyRunSetup RunSetupOf(const StudyRequest& q, const site::SiteParams& base_site,
                                             screening::Excitation excitation) {
  optimisation::UncertaintyRunSetup setup;
  setup.settings = q.settings;
  setup.speed = q.speed;
  setup.distances = q.distances;
  setup.excitation = excitation;
  setup.num_workers = q.threads;
  setup.cache_single_sample_sites = q.cache_every_site;
  setup.reference_density = base_site.soil.half_space.density;
  // Similar soils only where the study varies the soil (decided by its inputs, not by the
  // samples a shard draws): a study of the vehicle or the track keeps the soil's own table,
  // and shares its transfers with `screen`'s on disk.
  const bool soil_varies = std::any_of(q.spec.inputs.begin(), q.spec.inputs.end(), [](const io::UncertainInput& in) {
    return in.target == io::InputTarget::kSite && in.preset_key.rfind("soil.", 0) == 0;
  });
  if (q.soil_similarity && soil_varies && base_site.soil.layers.empty()) setup.similarity_reference = base_site.soil;
  setup.progress = q.progress;
  setup.cancel = q.cancel;
  {
    screening::ScreeningCase c;
    c.speed = setup.speed;
    c.distances = q.distances;
    c.excitation = excitation;
    screening::CheckCase(base_site, setup.settings, c);
  }
  return setup;
}

// The indices of this shard's samples (--shard i/N: index % N == i); none is an error.
std::vector<std::size_t> ShardIndices(const StudyRequest& q) {
  const std::size_t n_total = q.samples;
  std::vector<std::size_t> indices;
  for (std::size_t i = static_cast<std::size_t>(q.shard.first); i < n_total; i += static_cast<std::size_t>(q.shard.second))
    indices.push_back(i);
  if (indices.empty())
    throw ConfigError("--shard " + q.shard_text + ": no sample of the " + std::to_string(n_total) + " falls in it");
  return indices;
}

// The first-order probes as samples after the shard's (`num_indices`), each checked as a sample.
void AddProbeSamples(const io::UncertaintySpec& spec, const io::StudyBase& base, const site::SiteParams& base_site,
                     const vehicle::VehicleParams& base_vehicle, const ProbePlan& probes, std::size_t n_total,
                     std::size_t num_indices, std::vector<optimisation::UncertainSample>& samples) {
  for (const auto& v : ProbeValues(probes)) {
    try {
      samples.push_back(io::SampleCase(spec, base, base_site, base_vehicle, v, n_total + samples.size() - num_indices));
    } catch (const ConfigError& e) {
      throw ConfigError("the first-order probes (every input at its mean, each in turn times e^+-" +
                        CsvNumber(probes.step) + "; --no-elasticities skips them): " + e.what());
    }
  }
}

// The soil scale of each sample, as the evaluation applied it, into its rows (one per receiver).
void SetSoilScales(const std::vector<optimisation::UncertainSample>& samples, std::size_t num_indices,
                   std::size_t num_distances, double reference_density, std::vector<SampleRow>& rows) {
  for (std::size_t k = 0; k < num_indices; ++k) {
    site::SiteParams s = samples[k].site;
    const double scale = optimisation::NormaliseSoil(s, reference_density);
    for (std::size_t d = 0; d < num_distances; ++d) rows[k * num_distances + d].soil_scale = scale;
  }
}

}  // namespace

StudyRun RunStudy(const StudyRequest& q) {
  const io::UncertaintySpec& spec = q.spec;
  const io::StudyBase& base = q.base;
  const std::vector<double>& distances = q.distances;
  const auto excitation = screening::ParseExcitation(q.excitation_name);
  if (q.samples < 1) throw ConfigError("samples 0: give at least 1 sample");
  const auto base_vehicle = io::ParseVehicle(base.vehicle.text, base.vehicle.display, base.set_vehicle);
  const auto base_site = io::ParseSite(base.site.text, base.site.display, base.set_site);
  for (const auto& in : spec.inputs)
    if ((in.target == io::InputTarget::kLevelFactor || in.target == io::InputTarget::kSeed) &&
        excitation != screening::Excitation::kFull)
      throw ConfigError(in.where + ": the unevenness varies only with --excitation full (given: " + q.excitation_name +
                        ")");
  io::CheckInputs(spec, base);

  const optimisation::UncertaintyRunSetup setup = RunSetupOf(q, base_site, excitation);

  // ---- the samples of this shard and the probes, all drawn and checked before any run
  const std::size_t n_total = q.samples;
  const assessment::UnitDesign design(q.method, n_total, spec.inputs.size(), q.sample_seed);
  const std::vector<std::size_t> indices = ShardIndices(q);
  std::vector<std::vector<double>> values(indices.size());
  std::vector<optimisation::UncertainSample> samples;
  for (std::size_t k = 0; k < indices.size(); ++k) {
    for (std::size_t j = 0; j < spec.inputs.size(); ++j)
      values[k].push_back(assessment::Quantile(spec.inputs[j].distribution, design.At(indices[k], j)));
    samples.push_back(io::SampleCase(spec, base, base_site, base_vehicle, values[k], indices[k]));
  }
  const bool probe = q.elasticities && q.shard.first == 0;
  const ProbePlan probes = PlanProbes(spec, base);
  if (probe) AddProbeSamples(spec, base, base_site, base_vehicle, probes, n_total, indices.size(), samples);

  // ---- the screening runs: each sample's rows, each probe's metrics
  StudyRun out;
  out.info = DescribeStudy(q, base_vehicle.name, base_site.name);
  // The similar-soils shortcut moves results by the table's interpolation: a study with
  // it, or with it turned off, is another study than one run before it existed
  // (--combine refuses to mix them).
  if (setup.similarity_reference) out.info.screening += ";soil-similarity";
  else if (!q.soil_similarity) out.info.screening += ";no-soil-similarity";
  std::vector<SampleRow>& rows = out.rows;
  rows.resize(indices.size() * distances.size());
  std::vector<std::vector<std::vector<double>>> probe_metrics(samples.size() - indices.size());  // [probe][distance]
  std::mutex warnings_mutex;  // the screening's warnings, e.g. a speed near a sample soil's Rayleigh speed
  const auto t0 = std::chrono::steady_clock::now();
  out.stats = optimisation::EvaluateSamples(samples, setup, [&](std::size_t k, const screening::ScreeningResult& r) {
    if (!r.warnings.empty()) {
      const std::lock_guard lock(warnings_mutex);
      out.warnings.insert(r.warnings.begin(), r.warnings.end());
    }
    if (k >= indices.size()) {
      for (const auto& rr : r.receivers) probe_metrics[k - indices.size()].push_back(ReceiverMetrics(rr, r.dt));
      return;
    }
    for (std::size_t d = 0; d < r.receivers.size(); ++d) {
      SampleRow& row = rows[k * distances.size() + d];
      row.sample = indices[k];
      row.distance = distances[d];
      row.inputs = values[k];
      FillRow(row, q.plan, r.receivers[d], r.dt);
    }
  });
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  SetSoilScales(samples, indices.size(), distances.size(), setup.reference_density, rows);
  if (probe) out.elasticities = ProbeElasticities(probes, spec, distances, probe_metrics);
  return out;
}

namespace {

// The elasticity rows of one receiver and metric, by input key.
std::map<std::string, const ElasticityRow*> ElasticitiesAt(const StudyElasticities& el, double distance,
                                                           const std::string& metric) {
  std::map<std::string, const ElasticityRow*> out;
  for (const auto& r : el.rows)
    if (r.distance == distance && r.metric == metric) out[r.input] = &r;
  return out;
}

constexpr double kDbPerLn = 20.0 / 2.302585092994045684;  // L_v = 20 log10(v / v_ref): dL/d ln v [dB]

// The summaries at one distance (the fixed metrics, then each criterion's value) and each
// criterion's exceedance; metric_values: the fixed metrics over the samples.
void AddSummaries(StudyReport& rep, const StudyInfo& info, double d, const std::vector<const SampleRow*>& at,
                  assessment::SamplingMethod method, const std::vector<std::vector<double>>& metric_values) {
  const auto& metrics = StudyMetrics();
  for (std::size_t m = 0; m < metrics.size(); ++m)
    rep.summary.push_back({d, metrics[m].name, metrics[m].unit, assessment::Summarise(metric_values[m])});
  for (std::size_t c = 0; c < info.criteria.size(); ++c) {
    std::vector<double> v, lim;
    std::vector<char> ex;
    for (const SampleRow* r : at) {
      v.push_back(r->crit_value[c]);
      lim.push_back(r->crit_limit[c]);
      ex.push_back(r->crit_exceeded[c]);
    }
    rep.summary.push_back({d, info.criteria[c] + " " + info.criteria_metric[c],
                           info.criteria_in_vdb[c] ? "VdB" : "m/s", assessment::Summarise(v)});
    ExceedanceRow e;
    e.distance = d;
    e.criterion = c;
    e.e = assessment::EstimateExceedance(ex, method);
    e.limit_min = *std::min_element(lim.begin(), lim.end());
    e.limit_max = *std::max_element(lim.begin(), lim.end());
    if (info.criteria_standard[c] == "ns8176") {
      // v_w,95 over the samples against the class limit (the same in every sample).
      e.has_statistical_maximum = true;
      e.statistical_maximum = assessment::Summarise(metric_values[2]).statistical_maximum;
      e.statistical_maximum_exceeds = e.statistical_maximum > e.limit_max;
    }
    rep.exceedance.push_back(e);
  }
}

// The inputs that rank (`used`, indices into info.inputs) and their columns x over the
// samples at one distance: ln of the input where it is positive in every sample.
void RankingColumns(const StudyInfo& info, const std::vector<const SampleRow*>& at, std::vector<std::size_t>& used,
                    std::vector<std::vector<double>>& x) {
  for (std::size_t j = 0; j < info.inputs.size(); ++j) {
    if (!Rankable(info.inputs[j])) continue;
    std::vector<double> col;
    bool positive = true;
    for (const SampleRow* r : at) {
      col.push_back(r->inputs[j]);
      positive = positive && r->inputs[j] > 0.0;
    }
    if (positive)
      for (double& v : col) v = std::log(v);
    x.push_back(std::move(col));
    used.push_back(j);
  }
}

// The first-order estimate of one metric at one distance over the ranked inputs.
struct FirstOrderInputs {
  std::vector<double> e, c;        // elasticity and sd / |mean| per used input (NaN: none)
  std::vector<std::string> note;   // why an input has no first-order share
  assessment::FirstOrderEstimate fo;
};

// The first-order shares of metric m at distance d from the elasticities at the inputs'
// means, over the inputs `used`; fills the metric's summary row (the last added for d)
// with the value at the means and the first-order std.
FirstOrderInputs FirstOrderAt(StudyReport& rep, const StudyInfo& info, const StudyElasticities& elasticities,
                              double d, std::size_t m, const std::vector<std::size_t>& used) {
  const auto& metrics = StudyMetrics();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  FirstOrderInputs f{std::vector<double>(used.size(), nan), std::vector<double>(used.size(), nan),
                     std::vector<std::string>(used.size()), {}};
  auto& e = f.e;
  auto& c = f.c;
  auto& fo_note = f.note;
  auto& fo = f.fo;
  if (elasticities.present) {
    const auto at_el = ElasticitiesAt(elasticities, d, metrics[m].name);
    for (std::size_t k = 0; k < used.size(); ++k) {
      const auto it = at_el.find(info.inputs[used[k]]);
      if (it == at_el.end()) {
        fo_note[k] = "not in elasticities.csv";
        continue;
      }
      const ElasticityRow& er = *it->second;
      c[k] = er.input_mean != 0.0 ? er.input_sd / std::abs(er.input_mean) : nan;
      e[k] = er.elasticity;
      fo_note[k] = er.note;
    }
    fo = assessment::FirstOrderShares(e, c);
    if (!at_el.empty()) {
      SummaryRow& srow = rep.summary[rep.summary.size() - (metrics.size() + info.criteria.size()) + m];
      srow.has_first_order = true;
      srow.value_at_mean = at_el.begin()->second->value_at_mean;
      srow.first_order_std = metrics[m].logarithmic ? srow.value_at_mean * fo.relative_std : kDbPerLn * fo.relative_std;
    }
  } else {
    for (auto& n : fo_note) n = "no elasticities (assess --no-elasticities, or combined shards without shard 0)";
  }
  return f;
}

// The ranking rows of metric m at distance d: the inputs by SRC^2 share, with their
// first-order shares and ranks.
void AddRankingRows(StudyReport& rep, const StudyInfo& info, double d, std::size_t m,
                    const std::vector<std::size_t>& used, const assessment::RegressionRanking& reg,
                    const FirstOrderInputs& f) {
  const auto& metrics = StudyMetrics();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const auto& e = f.e;
  const auto& c = f.c;
  const auto& fo = f.fo;
  std::vector<std::size_t> order(used.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return reg.shares[a] > reg.shares[b]; });
  std::vector<std::size_t> fo_order;
  for (std::size_t k = 0; k < used.size(); ++k)
    if (std::isfinite(e[k]) && std::isfinite(c[k])) fo_order.push_back(k);
  std::stable_sort(fo_order.begin(), fo_order.end(),
                   [&](std::size_t a, std::size_t b) { return fo.shares[a] > fo.shares[b]; });
  std::vector<int> fo_rank(used.size(), 0);
  if (fo.valid)
    for (std::size_t r = 0; r < fo_order.size(); ++r) fo_rank[fo_order[r]] = static_cast<int>(r + 1);
  int rank = 0;
  for (std::size_t k : order) {
    RankingRow row;
    row.distance = d;
    row.metric = metrics[m].name;
    row.input = info.inputs[used[k]];
    row.coefficient = reg.coefficients[k];
    row.share = reg.shares[k];
    row.r_squared = reg.r_squared;
    row.valid = reg.valid;
    row.note = reg.note;
    row.rank = ++rank;
    row.elasticity = e[k];
    row.input_cov = c[k];
    row.first_order_share = fo_rank[k] > 0 ? fo.shares[k] : nan;
    row.first_order_rank = fo_rank[k];
    row.first_order_note = fo_rank[k] > 0 ? "" : !f.note[k].empty() ? f.note[k] : fo.note;
    rep.ranking.push_back(std::move(row));
  }
}

}  // namespace

StudyReport ComputeReport(const StudyInfo& info, const std::vector<SampleRow>& rows,
                          const StudyElasticities& elasticities) {
  StudyReport rep;
  const auto method = assessment::ParseSamplingMethod(info.method);
  const auto& metrics = StudyMetrics();
  rep.ranking_method =
      "standardised regression coefficients of ln(metric) (L_v: the level itself) on the inputs (ln of inputs "
      "positive in every sample; seeds left out), share = SRC^2; R^2 = sum of the shares for independent inputs";
  if (elasticities.present)
    rep.first_order_method =
        "first-order shares (e c)^2 / sum (e c)^2: e = d ln(metric) / d ln(input) by central differences at the "
        "inputs' means (step " + CsvNumber(elasticities.step) + " in ln x; L_v: of its rms velocity), c = sd / |mean| "
        "of the input's distribution; seeds and discrete inputs have no elasticity";
  for (double d : info.distances) {
    const auto at = RowsAt(rows, d);
    if (at.empty()) throw ConfigError("assess: no samples at " + CsvNumber(d) + " m");
    // ---- summaries: the fixed metrics, then each criterion's value
    std::vector<std::vector<double>> metric_values(metrics.size());
    for (const SampleRow* r : at)
      for (std::size_t m = 0; m < metrics.size(); ++m) metric_values[m].push_back(r->metrics[m]);
    AddSummaries(rep, info, d, at, method, metric_values);
    // ---- ranking
    std::vector<std::size_t> used;
    std::vector<std::vector<double>> x;
    RankingColumns(info, at, used, x);
    for (std::size_t m = 0; m < metrics.size(); ++m) {
      std::vector<double> y = metric_values[m];
      bool positive = metrics[m].logarithmic;
      for (double v : y) positive = positive && v > 0.0;
      if (positive)
        for (double& v : y) v = std::log(v);
      const auto reg = assessment::StandardisedRegression(x, y);
      // The first-order shares from the elasticities at the means, over the same inputs.
      const FirstOrderInputs f = FirstOrderAt(rep, info, elasticities, d, m, used);
      AddRankingRows(rep, info, d, m, used, reg, f);
    }
  }
  return rep;
}

std::string StudyCsv(const StudyInfo& info) {
  CsvTable t({"key", "value"});
  auto row = [&](const char* k, const std::string& v) { t.AddRow({std::string(k), v}); };
  row("uncertainty", info.uncertainty);
  row("vehicle", info.vehicle);
  row("site", info.site);
  row("overrides", info.overrides);
  row("screening", info.screening);
  row("excitation", info.excitation);
  row("method", info.method);
  row("samples", std::to_string(info.samples_total));
  row("sample_seed", std::to_string(info.sample_seed));
  row("speed_m_per_s", CsvNumber(info.speed));
  row("distances_m", JoinNumbers(info.distances));
  row("inputs", Join(info.inputs));
  row("criteria", Join(info.criteria));
  row("criteria_metric", Join(info.criteria_metric));
  row("criteria_in_vdb", JoinInts(info.criteria_in_vdb));
  row("criteria_standard", Join(info.criteria_standard));
  row("shard", info.shard);
  return t.ToString();
}

StudyInfo ReadStudyCsv(const std::filesystem::path& file) {
  const io::CsvData d = io::ReadCsv(file);
  std::map<std::string, std::string> kv;
  const std::size_t ck = d.Column("key"), cv = d.Column("value");
  for (const auto& r : d.rows) kv[r[ck]] = r[cv];
  auto get = [&](const char* k) {
    const auto it = kv.find(k);
    if (it == kv.end()) throw ConfigError(file.string() + ": no row '" + k + "' (not a railvib assess study.csv)");
    return it->second;
  };
  auto number = [&](const char* k) {
    const std::string s = get(k);
    try {
      std::size_t used = 0;
      const double v = std::stod(s, &used);
      if (used != s.size()) throw std::invalid_argument(s);
      return v;
    } catch (const std::exception&) {
      throw ConfigError(file.string() + ": row '" + std::string(k) + "' = '" + s + "' is not a number");
    }
  };
  StudyInfo info;
  info.uncertainty = get("uncertainty");
  info.vehicle = get("vehicle");
  info.site = get("site");
  info.overrides = get("overrides");
  info.screening = get("screening");
  info.excitation = get("excitation");
  info.method = get("method");
  (void)assessment::ParseSamplingMethod(info.method);
  info.samples_total = static_cast<std::size_t>(number("samples"));
  info.sample_seed = std::stoull(get("sample_seed"));
  info.speed = number("speed_m_per_s");
  for (const auto& s : Split(get("distances_m"))) info.distances.push_back(std::stod(s));
  info.inputs = Split(get("inputs"));
  info.criteria = Split(get("criteria"));
  info.criteria_metric = Split(get("criteria_metric"));
  for (const auto& s : Split(get("criteria_in_vdb"))) info.criteria_in_vdb.push_back(std::stoi(s));
  info.criteria_standard = Split(get("criteria_standard"));
  if (info.criteria_metric.size() != info.criteria.size() || info.criteria_in_vdb.size() != info.criteria.size() ||
      info.criteria_standard.size() != info.criteria.size())
    throw ConfigError(file.string() + ": the criteria rows have different lengths");
  info.shard = get("shard");
  return info;
}

std::string SamplesCsv(const StudyInfo& info, const std::vector<SampleRow>& rows) {
  std::vector<std::string> cols{"sample_index", "distance_m"};
  for (const auto& in : info.inputs) cols.push_back(in);
  cols.push_back("soil_scale");
  for (const auto& m : StudyMetrics()) cols.push_back(m.column);
  for (std::size_t c = 0; c < info.criteria.size(); ++c) {
    cols.push_back(CritValueColumn(info, c));
    cols.push_back(CritLimitColumn(info, c));
    cols.push_back(CritExceededColumn(info, c));
  }
  CsvTable t(cols);
  for (const auto& r : rows) {
    std::vector<CsvTable::Cell> row{static_cast<double>(r.sample), r.distance};
    for (double x : r.inputs) row.push_back(x);
    row.push_back(r.soil_scale);
    for (double x : r.metrics) row.push_back(x);
    for (std::size_t c = 0; c < info.criteria.size(); ++c) {
      row.push_back(r.crit_value[c]);
      row.push_back(r.crit_limit[c]);
      row.push_back(static_cast<double>(r.crit_exceeded[c]));
    }
    t.AddRow(std::move(row));
  }
  return t.ToString();
}

std::vector<SampleRow> ReadSamplesCsv(const std::filesystem::path& file, const StudyInfo& info) {
  const io::CsvData d = io::ReadCsv(file);
  const std::size_t c_sample = d.Column("sample_index"), c_dist = d.Column("distance_m"), c_s = d.Column("soil_scale");
  std::vector<std::size_t> c_in, c_m, c_v, c_l, c_e;
  for (const auto& in : info.inputs) c_in.push_back(d.Column(in));
  for (const auto& m : StudyMetrics()) c_m.push_back(d.Column(m.column));
  for (std::size_t c = 0; c < info.criteria.size(); ++c) {
    c_v.push_back(d.Column(CritValueColumn(info, c)));
    c_l.push_back(d.Column(CritLimitColumn(info, c)));
    c_e.push_back(d.Column(CritExceededColumn(info, c)));
  }
  std::vector<SampleRow> rows;
  for (std::size_t i = 0; i < d.rows.size(); ++i) {
    SampleRow r;
    r.sample = static_cast<std::size_t>(d.Number(i, c_sample));
    r.distance = d.Number(i, c_dist);
    r.soil_scale = d.Number(i, c_s);
    for (auto c : c_in) r.inputs.push_back(d.Number(i, c));
    for (auto c : c_m) r.metrics.push_back(d.Number(i, c));
    for (std::size_t c = 0; c < info.criteria.size(); ++c) {
      r.crit_value.push_back(d.Number(i, c_v[c]));
      r.crit_limit.push_back(d.Number(i, c_l[c]));
      r.crit_exceeded.push_back(d.Number(i, c_e[c]) != 0.0 ? 1 : 0);
    }
    rows.push_back(std::move(r));
  }
  return rows;
}

void CombineShards(const std::vector<std::filesystem::path>& dirs, StudyInfo& info, std::vector<SampleRow>& rows,
                   StudyElasticities& elasticities) {
  if (dirs.empty()) throw ConfigError("--combine: give the shards' directories, comma-separated");
  rows.clear();
  elasticities = {};
  std::string elasticities_text;
  std::filesystem::path elasticities_dir;
  for (const auto& dir : dirs) {
    const auto f = dir / "elasticities.csv";
    if (!std::filesystem::exists(f)) continue;
    const std::string text = io::ReadTextFile(f);
    if (elasticities.present && text != elasticities_text)
      throw ConfigError("--combine: " + f.string() + " differs from " + (elasticities_dir / "elasticities.csv").string() +
                        ": the shards are not of one study");
    if (!elasticities.present) {
      elasticities = ReadElasticitiesCsv(f);
      elasticities_text = text;
      elasticities_dir = dir;
    }
  }
  std::string first_text;
  for (std::size_t k = 0; k < dirs.size(); ++k) {
    StudyInfo s = ReadStudyCsv(dirs[k] / "study.csv");
    const std::string shard = s.shard;
    s.shard.clear();
    const std::string text = StudyCsv(s);
    if (k == 0) {
      info = s;
      first_text = text;
    } else if (text != first_text) {
      throw ConfigError("--combine: " + dirs[k].string() + "/study.csv describes another study than " +
                        dirs[0].string() + "/study.csv (uncertainty, presets, method, samples, seed, speed, "
                        "distances, inputs and criteria must agree; only the shard differs)");
    }
    auto part = ReadSamplesCsv(dirs[k] / "samples.csv", s);
    rows.insert(rows.end(), std::make_move_iterator(part.begin()), std::make_move_iterator(part.end()));
  }
  // Every sample at every distance exactly once.
  std::set<std::pair<std::size_t, double>> seen;
  for (const auto& r : rows) {
    if (r.sample >= info.samples_total)
      throw ConfigError("--combine: sample " + std::to_string(r.sample) + " is outside the study's " +
                        std::to_string(info.samples_total) + " samples");
    if (!seen.insert({r.sample, r.distance}).second)
      throw ConfigError("--combine: sample " + std::to_string(r.sample) + " at " + CsvNumber(r.distance) +
                        " m is in more than one shard");
  }
  const std::size_t want = info.samples_total * info.distances.size();
  if (seen.size() != want) {
    for (std::size_t i = 0; i < info.samples_total; ++i)
      for (double d : info.distances)
        if (!seen.count({i, d}))
          throw ConfigError("--combine: sample " + std::to_string(i) + " at " + CsvNumber(d) +
                            " m is in none of the shards (" + std::to_string(seen.size()) + " of " +
                            std::to_string(want) + " rows given): give every shard");
  }
  // The unsharded order: sample-major, then the study's distances.
  std::map<double, std::size_t> distance_index;
  for (std::size_t k = 0; k < info.distances.size(); ++k) distance_index[info.distances[k]] = k;
  std::sort(rows.begin(), rows.end(), [&](const SampleRow& a, const SampleRow& b) {
    return a.sample != b.sample ? a.sample < b.sample : distance_index[a.distance] < distance_index[b.distance];
  });
}

std::string SummaryCsv(const StudyInfo& info, const StudyReport& r) {
  CsvTable t({"distance_m", "metric", "unit", "samples", "mean_in_unit", "std_in_unit", "p05_in_unit", "p50_in_unit",
              "p95_in_unit", "min_in_unit", "max_in_unit", "mean_plus_1_8_std_in_unit", "method",
              "at_input_means_in_unit", "first_order_std_in_unit"});
  const CsvTable::Cell empty = std::string();
  for (const auto& s : r.summary)
    t.AddRow({s.distance, s.metric, s.unit, static_cast<double>(s.s.n), s.s.mean, s.s.std_dev, s.s.p05, s.s.p50,
              s.s.p95, s.s.min, s.s.max, s.s.statistical_maximum, info.method,
              s.has_first_order ? CsvTable::Cell{s.value_at_mean} : empty,
              s.has_first_order ? OrEmpty(s.first_order_std) : empty});
  return t.ToString();
}

std::string ExceedanceCsv(const StudyInfo& info, const StudyReport& r) {
  CsvTable t({"distance_m", "criterion", "standard", "metric", "unit", "samples", "exceeded", "probability",
              "std_error", "std_error_method", "limit_min_in_unit", "limit_max_in_unit",
              "v_w95_over_samples_m_per_s", "v_w95_over_samples_exceeds"});
  const std::string se = info.method == "mc" ? "binomial sqrt(p(1-p)/n)"
                                             : "binomial sqrt(p(1-p)/n) x sqrt(n/(n-1)): an upper bound for LHS";
  for (const auto& e : r.exceedance) {
    const std::size_t c = e.criterion;
    const CsvTable::Cell empty = std::string();
    t.AddRow({e.distance, info.criteria[c], info.criteria_standard[c], info.criteria_metric[c],
              std::string(info.criteria_in_vdb[c] ? "VdB" : "m/s"), static_cast<double>(e.e.n),
              static_cast<double>(e.e.exceeded), e.e.probability, e.e.std_error, se, e.limit_min, e.limit_max,
              e.has_statistical_maximum ? CsvTable::Cell{e.statistical_maximum} : empty,
              e.has_statistical_maximum ? CsvTable::Cell{e.statistical_maximum_exceeds ? 1.0 : 0.0} : empty});
  }
  return t.ToString();
}

std::string RankingCsv(const StudyReport& r) {
  CsvTable t({"distance_m", "metric", "rank", "input", "src", "share_of_variance", "r_squared", "valid", "note",
              "elasticity_at_mean_dlny_dlnx", "input_cov_sd_per_mean", "first_order_share_of_variance",
              "first_order_rank", "first_order_note"});
  for (const auto& k : r.ranking)
    t.AddRow({k.distance, k.metric, static_cast<double>(k.rank), k.input, k.coefficient, k.share, k.r_squared,
              k.valid ? 1.0 : 0.0, k.note, OrEmpty(k.elasticity), OrEmpty(k.input_cov), OrEmpty(k.first_order_share),
              k.first_order_rank > 0 ? CsvTable::Cell{static_cast<double>(k.first_order_rank)}
                                     : CsvTable::Cell{std::string()},
              k.first_order_note});
  return t.ToString();
}

std::string ElasticitiesCsv(const StudyElasticities& e) {
  CsvTable t({"distance_m", "metric", "unit", "input", "input_mean_in_input_unit", "input_sd_in_input_unit",
              "metric_at_means_in_unit", "elasticity_at_mean_dlny_dlnx", "step_in_ln_input", "note"});
  for (const auto& r : e.rows) {
    std::string unit;
    for (const auto& m : StudyMetrics())
      if (r.metric == m.name) unit = m.unit;
    t.AddRow({r.distance, r.metric, unit, r.input, r.input_mean, r.input_sd, r.value_at_mean, OrEmpty(r.elasticity),
              e.step, r.note});
  }
  return t.ToString();
}

StudyElasticities ReadElasticitiesCsv(const std::filesystem::path& file) {
  const io::CsvData d = io::ReadCsv(file);
  const std::size_t cd = d.Column("distance_m"), cm = d.Column("metric"), ci = d.Column("input"),
                    cmean = d.Column("input_mean_in_input_unit"), csd = d.Column("input_sd_in_input_unit"),
                    cv = d.Column("metric_at_means_in_unit"), ce = d.Column("elasticity_at_mean_dlny_dlnx"),
                    ch = d.Column("step_in_ln_input"), cn = d.Column("note");
  StudyElasticities e;
  e.present = true;
  for (std::size_t i = 0; i < d.rows.size(); ++i) {
    ElasticityRow r;
    r.distance = d.Number(i, cd);
    r.metric = d.rows[i][cm];
    r.input = d.rows[i][ci];
    r.input_mean = d.Number(i, cmean);
    r.input_sd = d.Number(i, csd);
    r.value_at_mean = d.Number(i, cv);
    r.elasticity = NumberOrNan(d, i, ce);
    r.note = d.rows[i][cn];
    e.step = d.Number(i, ch);
    e.rows.push_back(std::move(r));
  }
  return e;
}

void ReportJson(io::JsonWriter& j, const StudyInfo& info, const StudyReport& r) {
  j.Field("uncertainty", info.uncertainty).Field("vehicle", info.vehicle).Field("site", info.site);
  j.Field("overrides", info.overrides).Field("excitation", info.excitation).Field("method", info.method);
  j.Key("samples").Integer(static_cast<long long>(info.samples_total));
  j.Key("sample_seed").Integer(static_cast<long long>(info.sample_seed));
  j.Field("speed_m_per_s", info.speed).Field("distances_m", info.distances);
  j.Key("inputs").BeginArray();
  for (const auto& in : info.inputs) j.String(in);
  j.EndArray();
  j.Key("summary").BeginArray();
  for (const auto& s : r.summary) {
    j.BeginObject()
        .Field("distance_m", s.distance)
        .Field("metric", s.metric)
        .Field("unit", s.unit)
        .Field("mean", s.s.mean)
        .Field("std", s.s.std_dev)
        .Field("p05", s.s.p05)
        .Field("p50", s.s.p50)
        .Field("p95", s.s.p95)
        .Field("min", s.s.min)
        .Field("max", s.s.max)
        .Field("mean_plus_1_8_std", s.s.statistical_maximum);
    if (s.has_first_order) j.Field("at_input_means", s.value_at_mean).Field("first_order_std", s.first_order_std);
    j.EndObject();
  }
  j.EndArray();
  j.Key("exceedance").BeginArray();
  for (const auto& e : r.exceedance) {
    j.BeginObject().Field("distance_m", e.distance).Field("criterion", info.criteria[e.criterion]);
    j.Field("metric", info.criteria_metric[e.criterion]).Field("unit", info.criteria_in_vdb[e.criterion] ? "VdB" : "m/s");
    j.Field("probability", e.e.probability).Field("std_error", e.e.std_error);
    j.Key("exceeded").Integer(static_cast<long long>(e.e.exceeded));
    j.Field("limit_min", e.limit_min).Field("limit_max", e.limit_max);
    if (e.has_statistical_maximum)
      j.Field("v_w95_over_samples_m_per_s", e.statistical_maximum).FieldBool("v_w95_over_samples_exceeds",
                                                                            e.statistical_maximum_exceeds);
    j.EndObject();
  }
  j.EndArray();
  j.Field("ranking_method", r.ranking_method);
  if (r.first_order_method.empty()) j.Key("first_order_method").Null();
  else j.Field("first_order_method", r.first_order_method);
  j.Key("ranking").BeginArray();
  for (const auto& k : r.ranking) {
    j.BeginObject().Field("distance_m", k.distance).Field("metric", k.metric).Key("rank").Integer(k.rank);
    j.Field("input", k.input).Field("src", k.coefficient).Field("share_of_variance", k.share);
    j.Field("r_squared", k.r_squared).FieldBool("valid", k.valid).Field("note", k.note);
    if (std::isfinite(k.elasticity)) j.Field("elasticity_at_mean", k.elasticity);
    else j.Key("elasticity_at_mean").Null();
    if (std::isfinite(k.input_cov)) j.Field("input_cov", k.input_cov);
    else j.Key("input_cov").Null();
    if (k.first_order_rank > 0) j.Field("first_order_share", k.first_order_share).Key("first_order_rank").Integer(k.first_order_rank);
    else j.Key("first_order_share").Null().Key("first_order_rank").Null();
    j.Field("first_order_note", k.first_order_note).EndObject();
  }
  j.EndArray();
}

std::string StudyJson(const StudyInfo& info, const StudyReport& r, const StudyRun* run) {
  io::JsonWriter j;
  j.BeginObject().Key("schema_version").Integer(kSchemaVersion).Field("command", "assess");
  ReportJson(j, info, r);
  if (run) {
    j.Field("seconds", run->seconds).Key("distinct_sites").Integer(static_cast<long long>(run->stats.num_sites));
    j.Key("screenings").Integer(static_cast<long long>(run->stats.num_screenings));
    j.Key("soil_scaled_samples").Integer(static_cast<long long>(run->stats.num_soil_scaled));
    j.Key("similar_soil_samples").Integer(static_cast<long long>(run->stats.num_similar_soil));
  }
  j.EndObject();
  return j.str();
}

}  // namespace railvib::study
