// granwave's Python module (_granwave, wrapped by python/granwave/__init__.py): the CLI's
// study steps as functions. Like apps/granwave/main.cpp it only calls study/ and io/; every
// number comes from the same code path as `granwave relax`, `run` and `analyse`, so the module
// and the CLI give the same files bit for bit (python/tests/test_module.py checks it).
//
// The GIL is released while relaxing, stepping and analysing; a progress callback (phase, done,
// total) is called with the GIL held, at most every `progress_interval` seconds. An exception it
// raises (also KeyboardInterrupt, which the callback's signal check raises on Ctrl-C) ends the
// phase and reaches the caller. Errors: granwave::Error -> granwave.Error (a ValueError: bad
// input, the CLI's message), InstabilityError -> granwave.InstabilityError (a RuntimeError),
// Interrupted -> KeyboardInterrupt.
#include <H5Cpp.h>
#include <fmt/format.h>
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <chrono>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "granwave/analysis/effective_medium.hpp"
#include "granwave/core/error.hpp"
#include "granwave/core/progress.hpp"
#include "granwave/core/version.hpp"
#include "granwave/io/analysis_file.hpp"
#include "granwave/io/config.hpp"
#include "granwave/io/hdf5_util.hpp"
#include "granwave/io/results_file.hpp"
#include "granwave/packing/packing_file.hpp"
#include "granwave/packing/packing_import.hpp"
#include "granwave/study/analyse_case.hpp"
#include "granwave/study/output_folder.hpp"
#include "granwave/study/relax_case.hpp"
#include "granwave/study/wave_experiment.hpp"

#ifdef GRANWAVE_HAVE_OPENMP
#include <omp.h>
#endif

namespace py = pybind11;
using namespace granwave;

namespace {

// A relaxed packing and what its file would record.
struct PyPacking {
  Packing packing;
  PackingInfo info;
  RelaxationReport report;
  Tensor3 stress{};
  bool has_stress = false;
};

// The Progress of a call: quiet unless `echo`, and telling `callback` (may be None).
Progress make_progress(bool echo, const py::object& callback, double interval_s) {
  if (callback.is_none()) return Progress(!echo);
  Progress::Listener listener = [callback](const std::string& phase, std::int64_t done, std::int64_t total) {
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) throw py::error_already_set();  // Ctrl-C while stepping
    callback(phase, done, total);
  };
  return Progress(!echo, std::move(listener),
                  std::chrono::milliseconds(static_cast<std::int64_t>(std::max(0.0, interval_s) * 1000.0)));
}

// OpenMP threads for one call (None: as they are), restored afterwards.
class ThreadScope {
 public:
  explicit ThreadScope(std::optional<int> threads) {
#ifdef GRANWAVE_HAVE_OPENMP
    previous_ = omp_get_max_threads();
    if (threads) {
      if (*threads < 0) throw Error(fmt::format("threads = {}: give a whole number >= 0 (0: all cores) or None", *threads));
      omp_set_num_threads(*threads == 0 ? omp_get_num_procs() : *threads);
    }
#else
    (void)threads;
#endif
  }
  ~ThreadScope() {
#ifdef GRANWAVE_HAVE_OPENMP
    omp_set_num_threads(previous_);
#endif
  }
  ThreadScope(const ThreadScope&) = delete;
  ThreadScope& operator=(const ThreadScope&) = delete;

 private:
  int previous_ = 1;
};

// A read-only numpy view of `data` (shape, C order) that keeps `owner` alive.
template <typename T>
py::array view(const T* data, std::vector<py::ssize_t> shape, py::handle owner) {
  std::vector<py::ssize_t> strides(shape.size());
  py::ssize_t stride = sizeof(T);
  for (std::size_t k = shape.size(); k-- > 0;) {
    strides[k] = stride;
    stride *= shape[k];
  }
  py::array a(py::dtype::of<T>(), shape, strides, data, owner);
  a.attr("flags").attr("writeable") = false;  // the packing's own memory: copy it to change it
  return a;
}

PyPacking relax(const Config& config, bool echo, const py::object& callback, double interval, std::optional<int> threads) {
  ThreadScope scope(threads);
  Progress progress = make_progress(echo, callback, interval);
  py::gil_scoped_release release;
  RelaxedCase relaxed = relax_case(config, progress);
  return PyPacking{std::move(relaxed.packing), relaxed.info, relaxed.report, relaxed.stress, true};
}

// A LAMMPS data file or a table as the packing of `config` (`granwave run --packing FILE`),
// relaxed from its positions unless `relax` is false.
PyPacking import_file(const Config& config, const std::filesystem::path& path, bool relax, bool echo,
                      const py::object& callback, double interval, std::optional<int> threads) {
  ThreadScope scope(threads);
  Progress progress = make_progress(echo, callback, interval);
  if (detect_packing_format(path) == PackingFormat::Granwave) {
    throw Error(fmt::format("{}: is a granwave packing file; read it with granwave.Packing.load (or pass its path to run)",
                            path.string()));
  }
  py::gil_scoped_release release;
  Packing packing = import_packing(path, config);
  if (!relax) {
    PackingInfo info;
    info.config_toml = to_toml(config);
    info.stiffness = lattice_normal_stiffness(config);
    info.relaxed = false;
    return PyPacking{std::move(packing), info, {}, {}, false};
  }
  RelaxedCase relaxed = relax_packing(std::move(packing), config, progress);
  return PyPacking{std::move(relaxed.packing), relaxed.info, relaxed.report, relaxed.stress, true};
}

// The wave run of `config` from `packing` (relaxed first when None), its results written to
// `results_path` as `granwave run` writes them; `packing_file` is what the file's packing_file
// attribute records.
void run_to_file(const Config& config, const PyPacking* packing, const std::string& results_path,
                 const std::string& packing_file, bool contact_network, bool echo, const py::object& callback,
                 double interval, std::optional<int> threads) {
  ThreadScope scope(threads);
  Progress progress = make_progress(echo, callback, interval);
  if (packing) check_packing_matches(packing->info, config, packing_file.empty() ? "the packing given" : packing_file);
  py::gil_scoped_release release;
  Packing start = packing ? packing->packing : relax_case(config, progress).packing;
  WaveOptions options;
  options.contact_network = contact_network;
  options.packing_file = packing_file;
  const WaveResult result = run_wave(std::move(start), config, progress, options);
  write_results(results_path, config, result, packing_file);
}

// `granwave analyse` of a results file with `[analysis]` assignments on top of its case's.
void analyse_to_file(const std::string& results_path, const std::string& analysis_path,
                     const std::vector<std::string>& assignments) {
  AnalysisSettings settings;
  {
    const H5::H5File file = h5::open_checked(results_path, "granwave-results");
    const std::string origin = results_path + " (config attribute)";
    const Config recorded = parse_config(h5::read_string_attribute(file, "config", results_path), origin);
    validate(recorded, Purpose::Analysis);
    settings = analysis_settings(recorded, assignments, "analyse()");
  }
  py::gil_scoped_release release;
  write_analysis(analysis_path, analyse_results(results_path, settings));
}

// The format of a granwave file, after the checks every reader makes (format, version, schema,
// checksum). Throws Error for anything else.
std::string check_file(const std::filesystem::path& path) {
  std::string format;
  const H5::H5File file = h5::open_granwave(
      path.string(), {"granwave-results", "granwave-packing", "granwave-analysis", "granwave-checkpoint"}, &format);
  return format;
}

}  // namespace

PYBIND11_MODULE(_granwave, m) {
  m.doc() = "granwave's engine (use the `granwave` package, python/granwave/__init__.py)";
  H5::Exception::dontPrint();
  m.attr("__version__") = std::string(kVersion);

  static py::exception<Error> error(m, "Error", PyExc_ValueError);
  static py::exception<InstabilityError> instability(m, "InstabilityError", PyExc_RuntimeError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const Interrupted& e) {
      PyErr_SetString(PyExc_KeyboardInterrupt, e.what());
    } catch (const InstabilityError& e) {
      instability(e.what());
    } catch (const Error& e) {
      error(e.what());
    } catch (const H5::Exception& e) {
      error(fmt::format("HDF5: {} ({}); an input file is truncated or corrupted, or the output cannot be written",
                        e.getDetailMsg(), h5::hdf5_error_detail())
                .c_str());
    }
  });

  py::class_<Config>(m, "Config")
      .def_property_readonly("name", [](const Config& c) { return c.name; })
      .def("to_toml", [](const Config& c) { return to_toml(c); }, "the resolved case: every key, defaults filled in")
      .def("resolved_case_text", [](const Config& c) { return resolved_case_text(c); },
           "resolved.toml as `granwave run` writes it")
      .def("wave_duration", [](const Config& c) { return wave_duration(c); }, "the configured or automatic duration [s]")
      .def("theory_speed_monodisperse", [](const Config& c) { return theory_speed_monodisperse(c); },
           "l sqrt((k_n + k_t)/m) [m/s]")
      .def("particle_count", [](const Config& c) { return particle_count(c); });

  m.def("parse_config", &parse_config, py::arg("text"), py::arg("origin"));
  m.def("load_config", [](const std::filesystem::path& path) { return load_config(path); }, py::arg("path"));
  m.def("with_assignments", &with_assignments, py::arg("config"), py::arg("assignments"), py::arg("default_section"),
        py::arg("origin"));
  m.def("config_reference", &config_reference);

  py::class_<PyPacking>(m, "Packing")
      .def_property_readonly("positions", [](py::object self) {
        const auto& p = self.cast<const PyPacking&>().packing.particles;
        return view(&p.position.data()->x, {static_cast<py::ssize_t>(p.position.size()), 3}, self);
      })
      .def_property_readonly("radii", [](py::object self) {
        const auto& p = self.cast<const PyPacking&>().packing.particles;
        return view(p.radius.data(), {static_cast<py::ssize_t>(p.radius.size())}, self);
      })
      .def_property_readonly("layers", [](py::object self) {
        const auto& p = self.cast<const PyPacking&>().packing.particles;
        return view(p.layer.data(), {static_cast<py::ssize_t>(p.layer.size())}, self);
      })
      .def_property_readonly("frozen", [](py::object self) {
        const auto& p = self.cast<const PyPacking&>().packing.particles;
        return view(p.frozen.data(), {static_cast<py::ssize_t>(p.frozen.size())}, self);
      })
      .def_property_readonly("box_lo", [](const PyPacking& p) { return std::vector<double>{p.packing.box.lo.x, p.packing.box.lo.y, p.packing.box.lo.z}; })
      .def_property_readonly("box_hi", [](const PyPacking& p) { return std::vector<double>{p.packing.box.hi.x, p.packing.box.hi.y, p.packing.box.hi.z}; })
      .def_property_readonly("periodic", [](const PyPacking& p) {
        return std::vector<bool>{p.packing.box.periodic[0], p.packing.box.periodic[1], p.packing.box.periodic[2]};
      })
      .def_property_readonly("layer_count", [](const PyPacking& p) { return p.packing.layers; })
      .def_property_readonly("layer_spacing", [](const PyPacking& p) { return p.packing.layer_spacing; })
      .def_property_readonly("density", [](const PyPacking& p) { return p.packing.density; })
      .def_property_readonly("config_toml", [](const PyPacking& p) { return p.info.config_toml; })
      .def_property_readonly("info", [](const PyPacking& p) {
        py::dict d;
        d["stiffness"] = p.info.stiffness;
        d["relaxed"] = p.info.relaxed;
        d["relaxation_steps"] = p.info.relaxation_steps;
        d["residual_ratio"] = p.info.residual_ratio;
        d["kinetic_ratio"] = p.info.kinetic_ratio;
        d["coordination_number"] = p.info.coordination_number;
        if (p.info.has_state) {  // the static state (probe/packing_state.hpp)
          d["pressure"] = p.info.pressure;
          d["volume_fraction"] = p.info.volume_fraction;
          d["coordination_nonrattlers"] = p.info.coordination_nonrattlers;
          d["rattler_fraction"] = p.info.rattler_fraction;
        }
        return d;
      })
      .def_property_readonly("stress", [](const PyPacking& p) -> py::object {
        if (!p.has_stress) return py::none();
        py::array_t<double> a({3, 3});
        for (int k = 0; k < 9; ++k) a.mutable_data()[k] = p.stress[k];
        return a;
      })
      .def("save", [](const PyPacking& p, const std::filesystem::path& path) { save_packing(path, p.packing, p.info); }, py::arg("path"),
           "packing.h5 as `granwave relax` writes it (atomically)")
      .def_static("load", [](const std::filesystem::path& path) {
        PyPacking p;
        p.packing = load_packing(path, &p.info);
        return p;
      }, py::arg("path"));

  m.def("relax", &relax, py::arg("config"), py::arg("echo") = false, py::arg("progress") = py::none(),
        py::arg("progress_interval") = 0.2, py::arg("threads") = py::none());
  m.def("import_packing", &import_file, py::arg("config"), py::arg("path"), py::arg("relax") = true, py::arg("echo") = false,
        py::arg("progress") = py::none(), py::arg("progress_interval") = 0.2, py::arg("threads") = py::none());
  m.def("run_to_file", &run_to_file, py::arg("config"), py::arg("packing"), py::arg("results_path"),
        py::arg("packing_file") = "", py::arg("contact_network") = true, py::arg("echo") = false,
        py::arg("progress") = py::none(), py::arg("progress_interval") = 0.2, py::arg("threads") = py::none());
  m.def("analyse_to_file", &analyse_to_file, py::arg("results_path"), py::arg("analysis_path"),
        py::arg("assignments") = std::vector<std::string>{});
  m.def("effective_medium", [](const Config& c, double pressure, double volume_fraction, double coordination) {
        const SizeDistribution sizes = size_distribution(c);
        analysis::EffectiveMediumInput in;
        in.pressure = pressure;
        in.volume_fraction = volume_fraction;
        in.coordination = coordination;
        in.radius = sizes.mean_radius();
        in.grain_volume = sizes.mean_volume();
        in.particle_density = c.packing.density;
        const analysis::EffectiveMedium m = analysis::effective_medium(contact_law(c), in);
        py::dict d;
        d["contact_force"] = m.contact_force;
        d["overlap"] = m.overlap;
        d["k_n"] = m.k_n;
        d["k_t"] = m.k_t;
        d["bulk_modulus"] = m.bulk;
        d["shear_modulus"] = m.shear;
        d["p_speed"] = m.p_speed;
        d["s_speed"] = m.s_speed;
        return d;
      }, py::arg("config"), py::arg("pressure"), py::arg("volume_fraction"), py::arg("coordination"));
  m.def("check_file", &check_file, py::arg("path"));
  m.def("accept_files_without_checksum", &h5::accept_files_without_checksum, py::arg("accept"));
}
