// exozero._core: the pybind11 binding of the run plan and the loop (docs/architecture.md "Design decisions"). The
// Python API (python/exozero/__init__.py) is a thin layer over these functions; every number
// comes from the same C++ code the command line runs.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <optional>
#include <string>
#include <vector>

#include "control/registry.h"
#include "core/error.h"
#include "core/version.h"
#include "python/src/environments.h"
#include "scenarios/experiments/compare.h"
#include "scenarios/experiments/training.h"
#include "scenarios/reports/csv_table.h"
#include "scenarios/reports/run_columns.h"
#include "scenarios/reports/series_h5.h"

namespace py = pybind11;
using namespace exo;

namespace {

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

Array toArray(const std::vector<double>& v) {
  Array a(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

/// A run's columns: [(name, unit, values)], in the CSV's order.
py::list columnsOf(const scenarios::RunResult& r) {
  py::list out;
  for (const auto& c : scenarios::runColumns(r)) out.append(py::make_tuple(c.name, c.unit, toArray(c.values)));
  return out;
}

/// loadScenario + runCompare (keepRuns), the same calls as `exozero compare` (app/main.cpp's
/// runCompareCommand) without writing files: (summary.json as text, [(run name, columns)]).
py::tuple runCompare(const std::string& file, const std::vector<std::string>& controllers,
                     std::optional<double> duration, const std::vector<std::string>& sets, int threads) {
  scenarios::CompareReport rep;
  {
    py::gil_scoped_release release;
    const scenarios::Scenario sc = scenarios::loadScenario(file, sets);
    scenarios::CompareOptions o;
    o.controllers = controllers;
    o.duration = duration;
    o.threads = threads;
    o.plots = false;
    o.keepRuns = true;
    rep = scenarios::runCompare(sc, o, nullptr);
  }
  py::list runs;
  for (const auto& r : rep.runs) runs.append(py::make_tuple(r.controller, columnsOf(r)));
  return py::make_tuple(rep.summary.dump(), runs);
}

/// The environments' settings: a training configuration file (`exozero train`'s) and/or scenario
/// files, then the options given (None = the configuration's or the default).
struct SettingsArgs {
  std::optional<std::string> config;
  std::vector<std::string> scenarios;
  std::vector<std::string> sets;
  std::optional<double> episodeDuration;
  std::optional<std::string> layout;
  std::optional<bool> randomize;
  std::optional<std::uint64_t> populationSeed, subjectPool;
  std::optional<double> ceWeight, chatteringWeight, failurePenalty;
  std::optional<double> period;
};

python::EnvSettings makeSettings(const SettingsArgs& a) {
  auto cfg = std::make_shared<scenarios::TrainingEnvConfig>();
  if (a.config) *cfg = scenarios::loadTrainingConfig(*a.config).env;
  if (!a.scenarios.empty()) {
    cfg->scenarios.clear();
    for (const auto& f : a.scenarios) cfg->scenarios.push_back(scenarios::loadScenario(f, a.sets));
  } else {
    EXO_THROW_UNLESS(a.config.has_value(), "scenario: expected a scenario file (or config=, a training configuration)");
    EXO_THROW_UNLESS(a.sets.empty(), "overrides: apply to scenario=; give the scenario file too");
  }
  if (a.episodeDuration) {
    EXO_THROW_UNLESS(*a.episodeDuration >= 0.05 && *a.episodeDuration <= 60.0,
                     "episode_duration: expected a number in [0.05, 60] s, got {}", *a.episodeDuration);
    cfg->episodeDuration = *a.episodeDuration;
  }
  if (a.layout) cfg->layout = scenarios::parseGainLayout(*a.layout);
  if (a.randomize) cfg->randomize = *a.randomize;
  if (a.populationSeed) cfg->populationSeed = *a.populationSeed;
  if (a.subjectPool) cfg->subjectPool = *a.subjectPool;
  auto weight = [](const char* key, std::optional<double> v, double& out, double hi) {
    if (!v) return;
    EXO_THROW_UNLESS(*v >= 0 && *v <= hi, "{}: expected a number in [0, {}], got {}", key, hi, *v);
    out = *v;
  };
  weight("ce_weight", a.ceWeight, cfg->reward.ceWeight, 1e3);
  weight("chattering_weight", a.chatteringWeight, cfg->reward.chatteringWeight, 1e3);
  weight("failure_penalty", a.failurePenalty, cfg->reward.failurePenalty, 1e6);
  (void)scenarios::gainActionBounds(scenarios::itsmcParams(cfg->aitsmc), cfg->layout);
  python::EnvSettings s;
  s.training = cfg;
  s.torquePeriod = a.period.value_or(0.0);
  s.torqueRandomize = a.randomize.value_or(false);
  return s;
}

py::dict episodeDict(const python::EpisodeSummary& e) {
  py::dict d;
  if (!e.valid) return d;
  d["return"] = e.episodeReturn;
  d["length"] = e.length;
  d["J"] = e.stats.J;
  d["ISE"] = e.stats.ise;
  d["tau_rms"] = e.stats.tauRms;
  d["cuff_rms"] = e.stats.cuffRms;
  d["failed"] = e.stats.failed;
  d["failure"] = e.stats.failure;
  d["episode_seed"] = e.stats.seed;
  return d;
}

void checkShape(const Array& a, std::vector<py::ssize_t> shape, const char* what) {
  bool ok = a.ndim() == static_cast<py::ssize_t>(shape.size());
  for (std::size_t i = 0; ok && i < shape.size(); ++i) ok = a.shape(static_cast<py::ssize_t>(i)) == shape[i];
  if (!ok) {
    std::string got = "(", want = "(";
    for (py::ssize_t i = 0; i < a.ndim(); ++i) got += (i ? ", " : "") + std::to_string(a.shape(i));
    for (std::size_t i = 0; i < shape.size(); ++i) want += (i ? ", " : "") + std::to_string(shape[i]);
    throw Error(fmt::format("{}: expected shape {}{}), got shape {}{})", what, want, shape.size() == 1 ? "," : "",
                            got, a.ndim() == 1 ? "," : ""));
  }
}

class PyEnv {
 public:
  PyEnv(const std::string& kind, const python::EnvSettings& s) : m_env(python::makeEnv(kind, s)) {}
  int observationDim() const { return m_env->observationDim(); }
  int actionDim() const { return m_env->actionDim(); }
  void reseed(std::uint64_t seed) { m_env->reseed(seed, 1000); }
  Array reset(std::optional<std::uint64_t> episodeSeed) {
    Array obs(observationDim());
    double* p = obs.mutable_data();
    {
      py::gil_scoped_release release;
      m_env->reset(episodeSeed, p);
    }
    return obs;
  }
  py::tuple step(const Array& action) {
    checkShape(action, {actionDim()}, "action");
    Array obs(observationDim());
    double* p = obs.mutable_data();
    const double* a = action.data();
    python::StepOutput r;
    {
      py::gil_scoped_release release;
      r = m_env->step(a, p);
    }
    return py::make_tuple(obs, r.reward, r.terminated, r.truncated);
  }
  std::uint64_t episodeSeed() const { return m_env->episodeSeed(); }
  py::dict lastEpisode() const { return episodeDict(m_env->lastEpisode()); }
  Array stepDetail() const { return toArray(m_env->stepDetail()); }
  std::string scenarioJson() const { return m_env->episodeScenarioJson(); }
  /// (low, high) of the action bounds: gain env, the gains' sigmoid bounds; torque env, the
  /// torque limits.
  py::tuple bounds() const {
    std::vector<double> lo, hi;
    if (auto* g = dynamic_cast<python::GainEnv*>(m_env.get())) {
      for (const auto& b : g->actionMap().bounds()) {
        lo.push_back(b.lo);
        hi.push_back(b.hi);
      }
    } else if (auto* t = dynamic_cast<python::TorqueEnv*>(m_env.get())) {
      for (int i = 0; i < t->torqueLimit().size(); ++i) {
        lo.push_back(-t->torqueLimit()[i]);
        hi.push_back(t->torqueLimit()[i]);
      }
    }
    return py::make_tuple(toArray(lo), toArray(hi));
  }

 private:
  std::unique_ptr<python::EnvCore> m_env;
};

class PyVecEnv {
 public:
  PyVecEnv(const std::string& kind, int n, const python::EnvSettings& s, int threads) : m_vec(kind, n, s, threads) {}
  int size() const { return m_vec.size(); }
  int threads() const { return m_vec.threads(); }
  int observationDim() { return m_vec.env(0).observationDim(); }
  int actionDim() { return m_vec.env(0).actionDim(); }
  Array reset(std::optional<std::uint64_t> seed) {
    Array obs({size(), observationDim()});
    double* p = obs.mutable_data();
    {
      py::gil_scoped_release release;
      m_vec.reset(seed, p);
    }
    return obs;
  }
  py::tuple step(const Array& actions) {
    checkShape(actions, {size(), actionDim()}, "actions");
    Array obs({size(), observationDim()}), fin({size(), observationDim()}), rew(size());
    py::array_t<bool> term(size()), trunc(size());
    double *o = obs.mutable_data(), *f = fin.mutable_data(), *r = rew.mutable_data();
    bool *te = term.mutable_data(), *tr = trunc.mutable_data();
    const double* a = actions.data();
    {
      py::gil_scoped_release release;
      m_vec.step(a, o, r, te, tr, f);
    }
    return py::make_tuple(obs, rew, term, trunc, fin);
  }
  py::dict lastEpisode(int i) { return episodeDict(m_vec.env(checkIndex(i)).lastEpisode()); }
  std::uint64_t episodeSeed(int i) { return m_vec.env(checkIndex(i)).episodeSeed(); }
  double timeNativeLoop(int steps, const Array& actions) {
    checkShape(actions, {size(), actionDim()}, "actions");
    const double* a = actions.data();
    py::gil_scoped_release release;
    return m_vec.timeNativeLoop(steps, a);
  }

 private:
  int checkIndex(int i) const {
    EXO_THROW_UNLESS(i >= 0 && i < m_vec.size(), "index: expected 0..{}, got {}", m_vec.size() - 1, i);
    return i;
  }
  python::VecEnv m_vec;
};

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "exozero's C++ core: run/compare, the gain and torque environments, .sto export";
  m.attr("__version__") = kVersion;
  // Bad input is one line, as on the command line (main.cpp replaces newlines the same way).
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const Error& e) {
      std::string msg = e.what();
      std::replace(msg.begin(), msg.end(), '\n', ' ');
      PyErr_SetString(PyExc_ValueError, msg.c_str());
    }
  });

  m.def("controller_names", [] {
    std::vector<std::string> out;
    for (const auto& i : control::controllerInfos()) out.push_back(i.name);
    return out;
  });
  m.def("run_compare", &runCompare, py::arg("scenario"), py::arg("controllers"), py::arg("duration"),
        py::arg("sets"), py::arg("threads"));
  m.def("check_scenario", [](const std::string& file, const std::vector<std::string>& sets) {
    const scenarios::Scenario s = scenarios::loadScenario(file, sets);
    std::vector<std::string> names;
    for (const auto& c : s.controllers) names.push_back(c.name);
    return py::make_tuple(s.name, names);
  });
  // The series of a run directory read back (exozero.load_run): columns of a series.h5 group,
  // or of a run CSV, as [(name, unit, values)].
  m.def("read_series", [](const std::string& file, const std::string& group) {
    std::vector<scenarios::RunColumn> cols;
    {
      py::gil_scoped_release release;
      cols = scenarios::readH5Columns(file, group);
    }
    py::list out;
    for (const auto& c : cols) out.append(py::make_tuple(c.name, c.unit, toArray(c.values)));
    return out;
  });
  m.def("read_csv_series", [](const std::string& file) {
    scenarios::CsvTable t;
    {
      py::gil_scoped_release release;
      t = scenarios::readCsvTable(file);
    }
    py::list out;
    for (std::size_t i = 0; i < t.header.size(); ++i) {
      const std::string& h = t.header[i];
      const auto open = h.rfind(" [");
      const bool unit = open != std::string::npos && h.back() == ']';
      std::vector<double> v;
      v.reserve(t.rows.size());
      for (const auto& r : t.rows) v.push_back(r[i]);
      out.append(py::make_tuple(unit ? h.substr(0, open) : h, unit ? h.substr(open + 2, h.size() - open - 3) : "",
                                toArray(v)));
    }
    return out;
  });
  m.def("series_groups", [](const std::string& file, const std::string& group) { return scenarios::h5Children(file, group); });
  m.def("series_has", [](const std::string& file, const std::string& path) { return scenarios::h5Exists(file, path); });
  m.def("series_attribute", [](const std::string& file, const std::string& path, const std::string& name) {
    return scenarios::h5TextAttribute(file, path, name);
  });
  m.def("sto_column_names", &scenarios::stoColumnNames);
  m.def("format_sto", [](const std::string& name, const Array& time, const std::vector<std::string>& labels,
                         const std::vector<Array>& values) {
    EXO_THROW_UNLESS(labels.size() == values.size(), "format_sto: {} labels for {} columns", labels.size(), values.size());
    std::vector<double> t(time.data(), time.data() + time.size());
    std::vector<std::vector<double>> cols;
    for (const auto& v : values) cols.emplace_back(v.data(), v.data() + v.size());
    std::vector<std::pair<std::string, const std::vector<double>*>> refs;
    for (std::size_t i = 0; i < labels.size(); ++i) refs.emplace_back(labels[i], &cols[i]);
    return scenarios::formatSto(name, t, refs);
  });

  py::class_<python::EnvSettings>(m, "EnvSettings");
  m.def(
      "make_settings",
      [](std::optional<std::string> config, std::vector<std::string> scenarios, std::vector<std::string> sets,
         std::optional<double> episodeDuration, std::optional<std::string> layout, std::optional<bool> randomize,
         std::optional<std::uint64_t> populationSeed, std::optional<std::uint64_t> subjectPool,
         std::optional<double> ceWeight, std::optional<double> chatteringWeight,
         std::optional<double> failurePenalty, std::optional<double> period) {
        SettingsArgs a{config, scenarios, sets, episodeDuration, layout, randomize, populationSeed, subjectPool,
                       ceWeight, chatteringWeight, failurePenalty, period};
        py::gil_scoped_release release;
        return makeSettings(a);
      },
      py::arg("config"), py::arg("scenarios"), py::arg("sets"), py::arg("episode_duration"), py::arg("layout"),
      py::arg("randomize"), py::arg("population_seed"), py::arg("subject_pool"), py::arg("ce_weight"),
      py::arg("chattering_weight"), py::arg("failure_penalty"), py::arg("period"));

  py::class_<PyEnv>(m, "Env")
      .def(py::init<const std::string&, const python::EnvSettings&>())
      .def_property_readonly("observation_dim", &PyEnv::observationDim)
      .def_property_readonly("action_dim", &PyEnv::actionDim)
      .def("reseed", &PyEnv::reseed)
      .def("reset", &PyEnv::reset, py::arg("episode_seed") = py::none())
      .def("step", &PyEnv::step)
      .def_property_readonly("episode_seed", &PyEnv::episodeSeed)
      .def("last_episode", &PyEnv::lastEpisode)
      .def("step_detail", &PyEnv::stepDetail)
      .def("scenario_json", &PyEnv::scenarioJson)
      .def("bounds", &PyEnv::bounds);

  py::class_<PyVecEnv>(m, "VecEnv")
      .def(py::init<const std::string&, int, const python::EnvSettings&, int>())
      .def_property_readonly("size", &PyVecEnv::size)
      .def_property_readonly("threads", &PyVecEnv::threads)
      .def_property_readonly("observation_dim", &PyVecEnv::observationDim)
      .def_property_readonly("action_dim", &PyVecEnv::actionDim)
      .def("reset", &PyVecEnv::reset)
      .def("step", &PyVecEnv::step)
      .def("last_episode", &PyVecEnv::lastEpisode)
      .def("episode_seed", &PyVecEnv::episodeSeed)
      .def("time_native_loop", &PyVecEnv::timeNativeLoop);
}
