#include "assess_study.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "railvib/core/error.hpp"
#include "railvib/io/atomic_file.hpp"

namespace railvib::cli {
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

StudyReport ComputeReport(const StudyInfo& info, const std::vector<SampleRow>& rows) {
  StudyReport rep;
  const auto method = assessment::ParseSamplingMethod(info.method);
  const auto& metrics = StudyMetrics();
  rep.ranking_method =
      "standardised regression coefficients of ln(metric) (L_v: the level itself) on the inputs (ln of inputs "
      "positive in every sample; seeds left out), share = SRC^2; R^2 = sum of the shares for independent inputs";
  for (double d : info.distances) {
    const auto at = RowsAt(rows, d);
    if (at.empty()) throw ConfigError("assess: no samples at " + CsvNumber(d) + " m");
    // ---- summaries: the fixed metrics, then each criterion's value
    std::vector<std::vector<double>> metric_values(metrics.size());
    for (const SampleRow* r : at)
      for (std::size_t m = 0; m < metrics.size(); ++m) metric_values[m].push_back(r->metrics[m]);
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
    // ---- ranking
    std::vector<std::size_t> used;
    std::vector<std::vector<double>> x;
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
    for (std::size_t m = 0; m < metrics.size(); ++m) {
      std::vector<double> y = metric_values[m];
      bool positive = metrics[m].logarithmic;
      for (double v : y) positive = positive && v > 0.0;
      if (positive)
        for (double& v : y) v = std::log(v);
      const auto reg = assessment::StandardisedRegression(x, y);
      std::vector<std::size_t> order(used.size());
      for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
      std::stable_sort(order.begin(), order.end(),
                       [&](std::size_t a, std::size_t b) { return reg.shares[a] > reg.shares[b]; });
      int rank = 0;
      for (std::size_t k : order)
        rep.ranking.push_back({d, metrics[m].name, info.inputs[used[k]], reg.coefficients[k], reg.shares[k],
                               reg.r_squared, reg.valid, reg.note, ++rank});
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

void CombineShards(const std::vector<std::filesystem::path>& dirs, StudyInfo& info, std::vector<SampleRow>& rows) {
  if (dirs.empty()) throw ConfigError("--combine: give the shards' directories, comma-separated");
  rows.clear();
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
              "p95_in_unit", "min_in_unit", "max_in_unit", "mean_plus_1_8_std_in_unit", "method"});
  for (const auto& s : r.summary)
    t.AddRow({s.distance, s.metric, s.unit, static_cast<double>(s.s.n), s.s.mean, s.s.std_dev, s.s.p05, s.s.p50,
              s.s.p95, s.s.min, s.s.max, s.s.statistical_maximum, info.method});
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
  CsvTable t({"distance_m", "metric", "rank", "input", "src", "share_of_variance", "r_squared", "valid", "note"});
  for (const auto& k : r.ranking)
    t.AddRow({k.distance, k.metric, static_cast<double>(k.rank), k.input, k.coefficient, k.share, k.r_squared,
              k.valid ? 1.0 : 0.0, k.note});
  return t.ToString();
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
  for (const auto& s : r.summary)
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
        .Field("mean_plus_1_8_std", s.s.statistical_maximum)
        .EndObject();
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
  j.Key("ranking").BeginArray();
  for (const auto& k : r.ranking) {
    j.BeginObject().Field("distance_m", k.distance).Field("metric", k.metric).Key("rank").Integer(k.rank);
    j.Field("input", k.input).Field("src", k.coefficient).Field("share_of_variance", k.share);
    j.Field("r_squared", k.r_squared).FieldBool("valid", k.valid).Field("note", k.note).EndObject();
  }
  j.EndArray();
}

}  // namespace railvib::cli
