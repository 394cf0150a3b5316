#pragma once
// The case file (TOML): its schema, its validation, and the resolved configuration.
//
// Every key has a type, a unit, a default and an allowed range; an unknown key, a wrong type or
// a value out of range is an Error that names the key, what is allowed, and (for unknown keys)
// the nearest valid key. `config_reference()` prints the whole schema (README's reference).
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "granwave/contact/contact_law.hpp"
#include "granwave/core/size_distribution.hpp"
#include "granwave/excite/pulse.hpp"

namespace granwave {

struct PackingConfig {
  int nx = 4, ny = 4;               // spheres per layer along x and y
  int layers = 200;                 // mobile layers along z
  double radius = 1e-3;             // a0 [m]
  double density = 2000.0;          // particle density [kg/m^3]
  double overlap_ratio = 1e-3;      // delta / a0
  double polydispersity = 0.0;      // da / delta
  std::int64_t seed = 1;            // seed of the radius generator
  std::string boundary_z = "frozen_layers";  // frozen_layers | periodic | free (kind = fcc)
  // kind = "random" (packing/random_packing.hpp): nx, ny are the lateral size and layers the
  // mobile height in slabs (mean diameters), the radii follow `distribution` with `radius_spread`,
  // and the packing is compressed to target_pressure or target_volume_fraction.
  std::string kind = "fcc";                 // fcc | random
  std::string distribution = "uniform";     // uniform | lognormal | table (kind = random)
  std::string sieve_curve;                  // table: "d F, d F, ..." (diameter [m], cumulative mass fraction passing)
  double radius_spread = 0.0;               // uniform: half width / a0; lognormal: sigma of ln r
  double target_pressure = 0.0;             // [Pa] (kind = random; 0: use target_volume_fraction)
  double target_volume_fraction = 0.0;      // (kind = random; 0: use target_pressure)
  int copies = 1;                           // kind = random: the compressed box tiled copies x copies across x and y

  bool random() const { return kind == "random"; }

  double overlap() const { return overlap_ratio * radius; }           // delta [m]
  double half_width() const { return polydispersity * overlap(); }    // da [m]
};

struct ContactConfig {
  std::string model = "linear";       // normal law: linear | hertz
  double stiffness = 1e5;             // k [N/m] (linear)
  double youngs_modulus = 0.0;        // E [Pa] (hertz, mindlin; required there)
  double poisson_ratio = 0.25;        // nu (hertz, mindlin)
  double damping = 0.0;               // gamma_n [kg/s], a constant dashpot
  double restitution = 1.0;           // e; < 1: a dashpot that rebounds with e (instead of damping)
  std::string tangential = "none";    // none | linear | mindlin (unset: linear where tangential_stiffness > 0)
  double tangential_stiffness = 0.0;  // k_t [N/m] (tangential = linear)
  double friction = 0.0;              // mu
  double rolling_stiffness = 0.0;     // k_r [N/m] (0: no rolling resistance)
  double rolling_damping = 0.0;       // gamma_r [kg/s]
  double rolling_friction = 0.0;      // mu_r
};

struct RelaxationConfig {
  double force_tolerance = 1e-9;      // max |F| / mean contact force
  double kinetic_tolerance = 1e-12;   // (E_kin / N) / (elastic energy of a mean contact)
  std::int64_t max_steps = 2'000'000;
  double time_step = 0.0;             // [s]; 0: auto, 0.03 sqrt(m_min / k)
};

struct WaveConfig {
  double velocity = 1e-3;             // v0 given to the excited layer [m/s] (a driven pulse: its peak)
  std::string mode = "p";             // "p": the source moves along z (a P wave), "s": along x (an S wave), "rotation": spins about y
  std::string pulse = "kick";         // "kick" | "ricker" | "burst" (excite/pulse.hpp)
  double frequency = 0.0;             // [Hz] of a ricker or burst pulse (0: none, a kick)
  int cycles = 3;                     // periods of a burst
  double duration = 0.0;              // [s]; 0: auto, 1.15 x travel time at the theory speed
  double time_step = 1e-7;            // [s]
  double sample_interval = 1e-6;      // [s]
  int excited_layer = 0;
};

struct ProbeConfig {
  double slab_thickness = 0.0;        // [m] of the recording slabs of a random packing (0: the mean diameter)
};

struct NeighbourConfig {
  double skin = 0.05;                 // neighbour-list skin in units of a0
};

// How `granwave analyse` and `granwave paper` analyse a run (study/analyse_case.hpp maps these
// to AnalysisSettings; `granwave analyse DIR --set key=value` overrides them).
struct AnalysisConfig {
  int reference_layer = 50;           // the main lobe is taken here (layers from the source)
  int fit_first_layer = 50;           // the speed fits and the attenuation use layers
  int fit_last_layer = 150;           //   fit_first_layer .. fit_last_layer from the source
  double gate_margin = 1.05;          // no pick before distance / (gate_margin x fastest theory speed)
  double reflection_margin = 1.1;     // no pick after the earliest reflection at margin x that speed
  double front_fraction = 0.1;        // front: onset of the first lobe at this x its height
  double threshold_fraction = 0.1;    // threshold pick: this x the main lobe on its rising flank
  double track_tolerance = 2.0;       // the tracker searches +- this x the travel time between layers
  double attenuation_window = 3e-4;   // [s] window of the pulse spectra
  double cutoff_db = 20.0;            // [dB] cut-off: the drop below the low-frequency level
};

// What results.h5 stores beyond its primary record (docs/hdf5-layout.md, "Derived datasets").
struct OutputConfig {
  std::string derived = "none";       // "none": stress and sigma_zz; "all": also sigma_zz_scaled
  int deflate_level = 1;              // results.h5's datasets of >= 4 KiB (0: no compression)
};

struct Config {
  std::string name = "case";
  PackingConfig packing;
  ContactConfig contact;
  RelaxationConfig relaxation;
  WaveConfig wave;
  NeighbourConfig neighbours;
  ProbeConfig probe;
  AnalysisConfig analysis;
  OutputConfig output;
};

// Parses and validates TOML text; `origin` names the source in messages. Throws Error.
Config parse_config(const std::string& text, const std::string& origin);
// Reads and parses a case file. Throws Error (missing file, syntax, schema, ranges).
Config load_config(const std::filesystem::path& path);
// What a configuration is checked for. Run: everything a wave run needs (every command).
// Analysis: in addition, that the record is long enough for `granwave analyse`: a positive
// wave.duration must let the front, at the theory speed l sqrt(k/m), reach the last layer the
// speed fit uses (analysis::SpeedFitSettings: entries 10 .. 10 from the end, counted from the
// excited layer). A run too short for that is fine as a timing run, so `granwave run` only warns
// (analysis_duration_problem) and `granwave analyse` refuses.
enum class Purpose { Run, Analysis };
// Cross-key checks (time step stability, sampling, sizes). Throws Error.
void validate(const Config& config, Purpose purpose = Purpose::Run);
// The shortest wave.duration that reaches the last analysed layer [s] (0 if no layer is analysed).
double minimum_analysed_duration(const Config& config);
// "" when the record suits the analysis; otherwise what is wrong with wave.duration and the fix.
std::string analysis_duration_problem(const Config& config);

// The resolved configuration as TOML text: every key, defaults filled in.
std::string to_toml(const Config& config);
// The configuration with `key=value` assignments applied (key: "section.key", or a bare key of
// `default_section`; the value as in a TOML file), validated as a case file is. Throws Error
// naming the assignment (origin) and the fix.
Config with_assignments(const Config& config, const std::vector<std::string>& assignments, const std::string& default_section,
                        const std::string& origin);
// The schema as a Markdown table: section, key, type, unit, default, allowed values, meaning.
std::string config_reference();

// The contact law the configuration describes (parts and their constants).
ContactLaw contact_law(const Config& config);

// Derived quantities used by validation and the study; for a law whose stiffness depends on
// the overlap (Hertz, Mindlin), taken at the stiffest lattice contact (largest radii and
// overlap, delta + 2 da) where a bound is needed, and at the monodisperse lattice contact for
// the theory speed.
double smallest_mass(const Config& config);     // [kg]
// The radii of a random packing (packing.kind = "random"; a0 alone for a lattice).
SizeDistribution size_distribution(const Config& config);
// The spacing of the recording layers [m]: the lattice's d = (2 a0 - delta)/sqrt 2, or a random
// packing's slab thickness (probe.slab_thickness, or the mean diameter).
double layer_spacing(const Config& config);
// The overlap a random packing's mean contact force gives (from packing.target_pressure through
// p = Z phi <f> / (4 pi a0^2) with Z = 6, phi = 0.64; or overlap_ratio x a0 with a target volume
// fraction), for the time scales; delta for a lattice [m].
double typical_overlap(const Config& config);
// The box a random packing is made in, before compression: lateral nx, ny mean diameters and the
// height that holds `layers` slabs and two frozen slabs of 2 d_max, with room for compression to a
// volume fraction of 0.74, at 0.64 (the spheres it holds: `count`) [m].
struct RandomPackingSize {
  double lx = 0, ly = 0, lz = 0;
  double frozen_thickness = 0;  // 2 d_max
  std::int64_t count = 0;
};
RandomPackingSize random_packing_size(const Config& config);
double contact_duration(const Config& config);  // pi sqrt(m_red / k_n) of the lightest pair [s]
// The normal and tangential tangent stiffnesses of the monodisperse lattice contact
// (overlap delta, R* = a0 / 2) [N/m].
double lattice_normal_stiffness(const Config& config);
double lattice_tangential_stiffness(const Config& config);
// The rolling spring k_r of the law (0 without rolling resistance) [N/m].
double lattice_rolling_stiffness(const Config& config);
// "k = 1e+05 N/m" or "Hertz, E* = ... Pa (k_n = ... N/m at delta)": the law in messages.
std::string stiffness_summary(const Config& config);
double stability_limit(const Config& config);   // largest stable velocity-Verlet step [s]
// A wave.time_step with margin: half the stability limit, and at most 1/50 of the contact
// duration (what a failed run's advice proposes, and what `granwave study pressure` uses) [s].
double safe_time_step(const Config& config);
double relaxation_time_step(const Config& config);
double theory_speed_monodisperse(const Config& config);  // l sqrt((k_n + k_t)/m) [m/s]
// The speed of wave.mode's wave on the monodisperse lattice: the P speed above, or the S speed
// along z, l sqrt((k_n + k_t) / (2 m)) = v_P / sqrt 2 [m/s].
double mode_speed_monodisperse(const Config& config);
double wave_duration(const Config& config);     // the configured or automatic duration [s]
// The source's history from wave.pulse, velocity, frequency and cycles (excite/pulse.hpp).
Pulse wave_pulse(const Config& config);
// The axis the excited layer moves along: z (2) for wave.mode = "p", x (0) for "s"; the axis it
// spins about, y (1), for "rotation".
int source_axis(const Config& config);
// wave.mode = "rotation": the source spins its spheres (excite/source.hpp).
bool source_spins(const Config& config);
// The mode travels at the S speed: "s", and "rotation" (spins about y couple to x displacements
// along z, the S branch below the rotational gap).
bool shear_family(const Config& config);
// The highest frequency of the monodisperse lattice's branch of wave.mode along z, v / (pi d) [Hz]
// (the 1D chain's omega_max = 2 v / d, v the mode's long-wave speed and d the layer spacing; for
// S with tangential springs the spins' coupling bends the branch below this).
double lattice_cutoff_frequency(const Config& config);
// Critical damping of the lightest pair's contact, 2 sqrt(k_n m_red) with m_red = m_min / 2 [kg/s].
double critical_damping(const Config& config);

// The wave run's counts, one home for validation and the run (validate() has checked that they
// fit; called on a configuration it refuses, they throw Error rather than overflow).
std::int64_t wave_steps(const Config& config);    // llround(duration / time_step)
std::int64_t sample_every(const Config& config);  // steps between samples, llround(sample_interval / time_step) >= 1
std::int64_t wave_samples(const Config& config);  // recorded samples: wave_steps / sample_every + 1 (t = 0 included)
std::int64_t particle_count(const Config& config);  // spheres, frozen layers included
// Bytes of the wave run's recording: samples x (layers x (9 stress + 3 velocity [+ 3 spin with
// torques]) + time, kinetic, elastic) doubles.
std::size_t recording_bytes(const Config& config);
// Peak memory of a wave run, estimated: the particles, the recording, and a second copy of it
// (a checkpoint or the results file is written from a copy) [B].
std::size_t run_memory_bytes(const Config& config);
// This machine's physical memory [B] (0 if unknown).
std::size_t physical_memory_bytes();

// What a blow-up of the wave run most likely comes from, and the fix: a smaller wave.time_step
// (never one above half the step that failed), or, for a step well below the stability limit,
// that the step is probably not the cause.
std::string instability_advice(const Config& config);

// The schema's keys, for tools and tests: name ("section.key") and kind.
enum class KeyKind { Integer, Real, Text };
struct KeyInfo {
  std::string name;
  KeyKind kind;
};
std::vector<KeyInfo> schema_keys();

}  // namespace granwave
