#include "granwave/study/analyse_case.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <numbers>
#include <span>

#include "granwave/analysis/lattice_dynamics.hpp"
#include "granwave/core/error.hpp"
#include "granwave/core/lattice.hpp"
#include "granwave/core/sphere.hpp"
#include "granwave/core/stop.hpp"
#include "granwave/io/hdf5_util.hpp"

namespace granwave {

AnalysisSettings analysis_settings(const AnalysisConfig& c) {
  AnalysisSettings s;
  s.track.reference_entry = c.reference_layer;
  s.lobe_fit.first = c.fit_first_layer;
  s.lobe_fit.last = static_cast<long>(c.fit_last_layer) + 1;
  s.track.gate_margin = c.gate_margin;
  s.reflection_margin = c.reflection_margin;
  s.track.front_fraction = c.front_fraction;
  s.track.threshold_fraction = c.threshold_fraction;
  s.track.tolerance_steps = c.track_tolerance;
  s.attenuation.window = c.attenuation_window;
  s.attenuation.cutoff_db = c.cutoff_db;
  return s;
}

AnalysisSettings analysis_settings(const Config& recorded, const std::vector<std::string>& assignments,
                                   const std::string& origin) {
  for (const std::string& a : assignments) {
    const std::string key = a.substr(0, a.find('='));
    const auto dot = key.find('.');
    if (dot == std::string::npos) continue;
    std::string section = key.substr(0, dot);
    while (!section.empty() && section.front() == ' ') section.erase(section.begin());
    if (section != "analysis") {
      throw Error(fmt::format("{} \"{}\": the analysis reads a finished run and changes only [analysis] keys; to change "
                              "[{}], edit the case and run it again (granwave run CASE --out DIR --force)",
                              origin, a, section));
    }
  }
  return analysis_settings(with_assignments(recorded, assignments, "analysis", origin).analysis);
}

namespace {

// The [nt][nl] components (a, b) of the [nt][nl][3][3] dataset `stress`.
h5::Array<double> stress_component(const H5::H5File& file, const std::string& name, int a, int b) {
  const auto stress = h5::read_doubles(file, "stress", name);
  if (stress.dims.size() != 4 || stress.dims[2] != 3 || stress.dims[3] != 3)
    throw Error(fmt::format("{}: stress is not [nt][nl][3][3] and there is no sigma_zz; the file is inconsistent", name));
  h5::Array<double> out{std::vector<double>(stress.data.size() / 9), {stress.dims[0], stress.dims[1]}};
  for (std::size_t k = 0; k < out.data.size(); ++k) out.data[k] = stress.data[9 * k + 3 * a + b];
  return out;
}

// Component `a` of layer_spin [nt][nl][3] as [nt][nl].
h5::Array<double> spin_component(const H5::H5File& file, const std::string& name, int a) {
  if (!file.nameExists("layer_spin"))
    throw Error(fmt::format("{}: a rotational wave's run (mode = \"rotation\") without layer_spin; the file is incomplete", name));
  const auto spin = h5::read_doubles(file, "layer_spin", name);
  if (spin.dims.size() != 3 || spin.dims[2] != 3)
    throw Error(fmt::format("{}: layer_spin is not [nt][nl][3]; the file is inconsistent", name));
  h5::Array<double> out{std::vector<double>(spin.data.size() / 3), {spin.dims[0], spin.dims[1]}};
  for (std::size_t k = 0; k < out.data.size(); ++k) out.data[k] = spin.data[3 * k + a];
  return out;
}

}  // namespace

CaseData read_case_data(const std::filesystem::path& results_h5) {
  const std::string name = results_h5.string();
  H5::H5File file = h5::open_checked(name, "granwave-results");
  CaseData d;
  d.source = name;
  try {
    d.name = h5::read_string_attribute(file, "name", name);
    d.excited_layer = static_cast<int>(h5::read_int_attribute(file, "excited_layer", name));
    d.layer_spacing = h5::read_double_attribute(file, "layer_spacing", name);
    d.radius = h5::read_double_attribute(file, "radius", name);
    d.overlap = h5::read_double_attribute(file, "overlap", name);
    d.density = h5::read_double_attribute(file, "density", name);
    d.stiffness = h5::read_double_attribute(file, "stiffness", name);
    if (h5::has_attribute(file, "tangential_stiffness"))  // (files of earlier releases: no tangential spring in the theory)
      d.tangential_stiffness = h5::read_double_attribute(file, "tangential_stiffness", name);
    if (h5::has_attribute(file, "rolling_stiffness"))  // (earlier files: no rolling resistance in the theory)
      d.rolling_stiffness = h5::read_double_attribute(file, "rolling_stiffness", name);
    d.polydispersity = h5::read_double_attribute(file, "polydispersity", name);
    d.velocity = h5::read_double_attribute(file, "velocity", name);
    if (h5::has_attribute(file, "mode")) d.mode = h5::read_string_attribute(file, "mode", name);  // (earlier files: P)
    if (h5::has_attribute(file, "packing_kind")) d.packing_kind = h5::read_string_attribute(file, "packing_kind", name);
    if (d.mode != "p" && d.mode != "s" && d.mode != "rotation")
      throw Error(fmt::format("{}: mode = \"{}\" is not a wave mode granwave analyses (\"p\", \"s\" or \"rotation\")", name, d.mode));
    const bool spins = d.mode == "rotation";
    // the analysed component: sigma_zz (P), sigma_xz (S)
    const int row = d.mode == "s" ? 0 : 2;
    d.sigma_zz0 = h5::read_double_attribute(file, "sigma_zz0", name);
    // what the analysis file records of the results it analysed (a stale analysis shows)
    if (h5::has_attribute(file, "checksum")) d.checksum = h5::read_string_attribute(file, "checksum", name);

    auto time = h5::read_doubles(file, "time", name);
    auto z = h5::read_doubles(file, "layer_z", name);
    // sigma_zz, or where a file stores only the primary record, the zz component of `stress`
    // (the derived datasets are optional: docs/hdf5-layout.md, "Derived datasets")
    // (a rotational wave: the layers' spin about y [rad/s], at rest 0)
    auto szz = spins                                        ? spin_component(file, name, 1)
               : d.mode == "p" && file.nameExists("sigma_zz") ? h5::read_doubles(file, "sigma_zz", name)
                                                            : stress_component(file, name, row, 2);
    H5::Group eq = file.openGroup("equilibrium");
    auto rest = h5::read_doubles(eq, "layer_stress", name);
    const std::size_t nt = time.data.size(), nl = z.data.size();
    if (szz.dims.size() != 2 || szz.dims[0] != nt || szz.dims[1] != nl) {
      throw Error(fmt::format("{}: sigma_zz is not [{}][{}] (time x layer_z); the file is inconsistent", name, nt, nl));
    }
    if (rest.data.size() != 9 * nl) {
      throw Error(fmt::format("{}: equilibrium/layer_stress holds {} values, not [{}][3][3]; the file is inconsistent", name,
                              rest.data.size(), nl));
    }
    d.samples = nt;
    d.layers = nl;
    d.time = std::move(time.data);
    d.layer_z = std::move(z.data);
    d.rest_sigma_zz.resize(nl);
    for (std::size_t l = 0; l < nl; ++l) d.rest_sigma_zz[l] = spins ? 0.0 : rest.data[9 * l + 3 * row + 2];
    d.signal = std::move(szz.data);
    if (file.nameExists("layer_contacts")) {
      auto zc = h5::read_doubles(file, "layer_contacts", name);
      if (zc.data.size() != nt * nl) {
        throw Error(fmt::format("{}: layer_contacts holds {} values, not [{}][{}]; the file is inconsistent", name, zc.data.size(), nt, nl));
      }
      d.layer_contacts = std::move(zc.data);
    }
    for (std::size_t n = 0; n < nt; ++n)
      for (std::size_t l = 0; l < nl; ++l) d.signal[n * nl + l] -= d.rest_sigma_zz[l];

    H5::Group net = file.openGroup("contacts");
    auto branch = h5::read_doubles(net, "branch", name);
    auto weight = h5::read_doubles(net, "weight", name);
    const std::size_t nc = weight.data.size();
    if (branch.data.size() != 3 * nc) {
      throw Error(fmt::format("{}: contacts/branch holds {} values for {} weights; the file is inconsistent", name,
                              branch.data.size(), nc));
    }
    d.network.branch.resize(nc);
    for (std::size_t c = 0; c < nc; ++c) d.network.branch[c] = {branch.data[3 * c], branch.data[3 * c + 1], branch.data[3 * c + 2]};
    d.network.weight = std::move(weight.data);
    d.network.stiffness = h5::read_double_attribute(net, "stiffness", name);
    if (net.nameExists("normal_stiffness")) {
      d.network.normal_stiffness = h5::read_doubles(net, "normal_stiffness", name).data;
      d.network.tangential_stiffness = h5::read_doubles(net, "tangential_stiffness", name).data;
    }
    if (net.nameExists("first")) {  // connectivity (not in files of earlier releases)
      auto index = [&](const char* what) {
        const auto v = h5::read_ints(net, what, name).data;
        std::vector<std::uint32_t> out(v.size());
        for (std::size_t i = 0; i < v.size(); ++i) {
          if (v[i] < 0) throw Error(fmt::format("{}: contacts/{} holds a negative particle index; the file is corrupted", name, what));
          out[i] = static_cast<std::uint32_t>(v[i]);
        }
        return out;
      };
      d.network.first = index("first");
      d.network.second = index("second");
      d.network.force = h5::read_doubles(net, "force", name).data;
      d.network.arm_first = h5::read_doubles(net, "arm_first", name).data;
      d.network.arm_second = h5::read_doubles(net, "arm_second", name).data;
      d.network.frozen = h5::read_bytes(net, "frozen", name).data;
    }
    d.network.volume = h5::read_double_attribute(net, "volume", name);
    d.network.mass = h5::read_double_attribute(net, "mass", name);
  } catch (const H5::Exception& e) {
    throw Error(fmt::format("{}: reading the results failed ({}); the file is truncated or corrupted", name, e.getDetailMsg()));
  }
  if (d.samples >= 2) {
    d.sample_interval = (d.time.back() - d.time.front()) / static_cast<double>(d.samples - 1);
    for (std::size_t n = 0; n < d.samples; ++n) {
      const double expected = d.time.front() + static_cast<double>(n) * d.sample_interval;
      if (std::abs(d.time[n] - expected) > 1e-6 * d.sample_interval) {
        throw Error(fmt::format("{}: the time axis is not uniform (sample {} at {:.9g} s, expected {:.9g} s); "
                                "the Fourier analyses need uniform sampling", name, n, d.time[n], expected));
      }
    }
  }
  return d;
}

AnalysisResult analyse(const CaseData& data, const AnalysisSettings& settings) {
  const std::size_t nt = data.samples, nl = data.layers;
  if (nt < 3 || nl < 3 || data.time.size() != nt || data.layer_z.size() != nl || data.signal.size() != nt * nl) {
    throw Error(fmt::format("{}: {} samples x {} layers with {} times, {} layer positions and {} values; need at least 3 x 3 "
                            "and consistent sizes", data.source, nt, nl, data.time.size(), data.layer_z.size(), data.signal.size()));
  }
  if (data.excited_layer < 0 || static_cast<std::size_t>(data.excited_layer) >= nl) {
    throw Error(fmt::format("{}: excited_layer = {} is not one of the {} mobile layers", data.source, data.excited_layer, nl));
  }
  if (!(settings.reflection_margin >= 1.0)) {
    throw Error(fmt::format("analysis: reflection_margin = {} must be >= 1 (it scales the fastest speed up)", settings.reflection_margin));
  }
  if (!(data.layer_spacing > 0.0) || !(data.radius > 0.0) || !(data.density > 0.0) || !(data.stiffness > 0.0) ||
      !(data.sample_interval > 0.0)) {
    throw Error(fmt::format("{}: layer_spacing, radius, density, stiffness and the sample interval must be > 0", data.source));
  }

  AnalysisResult r;
  r.data = data;
  r.settings = settings;

  // Theory.
  TheoryResult& th = r.theory;
  th.tensor = analysis::stiffness_tensor(data.network);
  th.voigt = analysis::voigt_matrix(th.tensor.c);
  th.p_speed_z = analysis::p_wave_speed_z(th.tensor);
  th.christoffel = analysis::christoffel_speeds_xyz(th.tensor);
  th.major_asymmetry = analysis::major_asymmetry(th.tensor.c);
  th.minor_asymmetry = analysis::minor_asymmetry(th.tensor.c);
  th.lattice_spacing = lattice_branch_length(data.radius, data.overlap);
  th.particle_mass = sphere_mass_by_pow(data.radius, data.density);
  th.lattice_speed = th.lattice_spacing * std::sqrt((data.stiffness + data.tangential_stiffness) / th.particle_mass);
  th.s_speed_zx = std::sqrt(th.tensor(0, 2, 0, 2) / th.tensor.density);
  const bool shear = data.mode != "p";  // S and rotational waves: the S speed
  th.mode_speed = shear ? th.s_speed_zx : th.p_speed_z;
  // the monodisperse lattice's S wave along z: C_xzxz = C_zzzz / 2 with or without k_t
  // (a random packing: the crystal's speed at its typical overlap, 12 contacts a sphere, bounds
  // its network's, whose fronts can run ahead of the affine speed)
  const bool lattice_packing = data.packing_kind != "random";
  th.fastest_speed = shear ? std::max(th.lattice_speed / std::numbers::sqrt2, th.s_speed_zx)
                           : std::max(th.lattice_speed, th.p_speed_z);
  // the monodisperse lattice's dynamics with spins (tangential and rolling springs)
  const analysis::LayeredLattice crystal = analysis::square_layer_fcc(data.radius, data.overlap, data.density, data.stiffness,
                                                                       data.tangential_stiffness, data.rolling_stiffness);
  th.rotational_gap_frequency = lattice_packing ? analysis::rotational_gap_frequency(crystal) : std::nan("");
  try {
    th.relaxed = analysis::relaxed_moduli(data.network);
  } catch (const Error& e) {
    th.relaxed.why_not = e.what();  // recorded in analysis.h5 (theory/relaxed@why_not) and printed by `analyse`
  }
  if (th.relaxed.computed) {
    analysis::StiffnessTensor born = th.tensor, relaxed = th.tensor;
    born.c = th.relaxed.affine;
    relaxed.c = th.relaxed.relaxed;
    th.p_speed_z_born = analysis::p_wave_speed_z(born);
    th.p_speed_z_relaxed = analysis::p_wave_speed_z(relaxed);
    th.s_speed_zx_relaxed = std::sqrt(relaxed(0, 2, 0, 2) / relaxed.density);
    th.mode_speed_relaxed = shear ? th.s_speed_zx_relaxed : th.p_speed_z_relaxed;
    th.stress_term_share = th.relaxed.stress_term[analysis::index4(2, 2, 2, 2)] / th.relaxed.affine[analysis::index4(2, 2, 2, 2)];
    th.christoffel_relaxed = analysis::christoffel_speeds_xyz(relaxed);
  }
  th.reflection_speed = settings.reflection_margin * th.fastest_speed;

  // Geometry and reflection cut-off.
  const std::size_t e = static_cast<std::size_t>(data.excited_layer);
  const double d = data.layer_spacing;
  const double ze = data.layer_z[e];
  const double ztop = data.layer_z[nl - 1] + d, zbot = data.layer_z[0] - d;
  r.distance.resize(nl);
  r.t_reflect.resize(nl);
  r.earliest.resize(nl);
  for (std::size_t l = 0; l < nl; ++l) {
    const double z = data.layer_z[l];
    r.distance[l] = std::abs(z - ze);
    r.earliest[l] = data.time[0] + r.distance[l] / (settings.track.gate_margin * th.fastest_speed);
    const double path = z >= ze ? 2.0 * ztop - ze - z : ze + z - 2.0 * zbot;
    r.t_reflect[l] = path / th.reflection_speed;
  }

  // A stop request ends the analysis between its phases (nothing of it is written).
  const std::string stopped = fmt::format("the analysis of {}; no analysis.h5 was written", data.source);
  throw_if_stop_requested(stopped);

  // Pre-arrival noise and the picks.
  if (!(settings.noise_multiple >= 0.0)) {
    throw Error(fmt::format("analysis: noise_multiple = {} must be >= 0", settings.noise_multiple));
  }
  for (std::size_t l = 0; l < nl; ++l) {
    if (r.distance[l] < (settings.noise_min_layers - 0.5) * d) continue;
    const double quiet_until = 0.5 * r.distance[l] / th.reflection_speed;
    for (std::size_t n = 0; n < nt && data.time[n] - data.time[0] <= quiet_until; ++n)
      r.noise_level = std::max(r.noise_level, std::abs(data.signal[n * nl + l]));
  }
  analysis::PickSettings picks = settings.picks;
  picks.noise_floor = std::max(settings.picks.noise_floor, settings.noise_multiple * r.noise_level);
  r.noise_floor = picks.noise_floor;
  r.picks.resize(nl);
  std::vector<double> column(nt);
  for (std::size_t l = 0; l < nl; ++l) {
    for (std::size_t n = 0; n < nt; ++n) column[n] = data.signal[n * nl + l];
    r.picks[l] = analysis::pick_arrival(data.time, column, r.t_reflect[l], picks);
    r.gated_picks += static_cast<std::size_t>(analysis::gate_pick(r.picks[l], r.earliest[l]));
  }

  // Speed fits on the far side of the source.
  const bool upward = (nl - 1 - e) >= e;
  if (upward)
    for (std::size_t l = e; l < nl; ++l) r.fit_layers.push_back(l);
  else
    for (std::size_t l = e + 1; l-- > 0;) r.fit_layers.push_back(l);
  const std::size_t ne = r.fit_layers.size();
  std::vector<double> pos(ne), tp(ne), tt(ne), tq(ne);
  for (std::size_t i = 0; i < ne; ++i) {
    const auto& p = r.picks[r.fit_layers[i]];
    pos[i] = r.distance[r.fit_layers[i]];
    tp[i] = p.peak_time;
    tt[i] = p.threshold_time;
    tq[i] = p.precursor_time;
  }
  r.peak_fit = analysis::fit_speed(pos, tp, settings.fit);
  r.threshold_fit = analysis::fit_speed(pos, tt, settings.fit);
  r.precursor_fit = analysis::fit_speed(pos, tq, settings.fit);

  // The main lobe, followed from the reference layer, its flank and the front, gated.
  std::vector<double> gate_start(ne), cut(ne), floor(ne);
  for (std::size_t i = 0; i < ne; ++i) {
    const std::size_t l = r.fit_layers[i];
    gate_start[i] = r.earliest[l];
    cut[i] = r.t_reflect[l];
    floor[i] = r.picks[l].noise_floor;
  }
  // each fit entry's trace, contiguous (the signal is stored time-major), made once
  std::vector<double> traces(ne * nt);
  for (std::size_t i = 0; i < ne; ++i)
    for (std::size_t n = 0; n < nt; ++n) traces[i * nt + n] = data.signal[n * nl + r.fit_layers[i]];
  auto signal_of = [&](std::size_t i) { return std::span<const double>(traces).subspan(i * nt, nt); };
  r.tracked = analysis::track_main_lobe(data.time, signal_of, pos, gate_start, cut, floor, th.mode_speed, settings.track);
  r.front_time.resize(ne);
  for (std::size_t i = 0; i < ne; ++i) {
    const auto& p = r.picks[r.fit_layers[i]];
    const auto gate_first = std::lower_bound(data.time.begin(), data.time.end(), gate_start[i]) - data.time.begin();
    r.front_time[i] = analysis::front_pick(data.time, signal_of(i), p.precursor_index, p.precursor_height,
                                           static_cast<std::size_t>(gate_first), settings.track);
  }
  r.lobe_fit = analysis::fit_speed(pos, r.tracked.lobe_time, settings.lobe_fit);
  r.front_fit = analysis::fit_speed(pos, r.front_time, settings.lobe_fit);
  r.lobe_threshold_fit = analysis::fit_speed(pos, r.tracked.threshold_time, settings.lobe_fit);

  // The main pulse's spectra over distance: attenuation, cut-off, band peaks.
  throw_if_stop_requested(stopped);
  r.attenuation = analysis::attenuation(data.time, signal_of, pos, r.tracked.lobe_time, cut, r.lobe_fit.first, r.lobe_fit.last,
                                        r.lobe_fit.ok ? r.lobe_fit.speed : th.mode_speed, settings.attenuation);
  r.alpha_10khz = r.attenuation.alpha_at(10e3);
  if (r.attenuation.cutoff_frequency.size() > 150) r.cutoff_layer150 = r.attenuation.cutoff_frequency[150];

  // The contacts that open during the wave (net, per layer).
  if (!data.layer_contacts.empty()) {
    ContactChanges& cc = r.contacts;
    cc.available = true;
    cc.rest.assign(data.layer_contacts.begin(), data.layer_contacts.begin() + static_cast<std::ptrdiff_t>(nl));
    cc.opened_max.assign(nl, 0.0);
    cc.open_at_end.resize(nl);
    cc.open_total.assign(nt, 0.0);
    for (std::size_t n = 0; n < nt; ++n)
      for (std::size_t l = 0; l < nl; ++l) {
        const double lost = cc.rest[l] - data.layer_contacts[n * nl + l];
        cc.opened_max[l] = std::max(cc.opened_max[l], lost);
        cc.open_total[n] += lost;
      }
    for (std::size_t l = 0; l < nl; ++l) {
      cc.open_at_end[l] = cc.rest[l] - data.layer_contacts[(nt - 1) * nl + l];
      cc.opened_max_total += cc.opened_max[l];
      cc.reclosed_total += cc.opened_max[l] - std::max(cc.open_at_end[l], 0.0);
      cc.rest_total += cc.rest[l];
    }
  }

  // Spectra and dispersion.
  throw_if_stop_requested(stopped);
  r.spectra = analysis::layer_spectra(data.signal, nt, nl, data.sample_interval);
  std::size_t nd = nt;
  if (settings.dispersion_before_reflection) {
    const double t_first = *std::min_element(r.t_reflect.begin(), r.t_reflect.end());
    nd = static_cast<std::size_t>(std::lower_bound(data.time.begin(), data.time.end(), t_first) - data.time.begin());
    if (nd < 3) {
      throw Error(fmt::format("{}: only {} samples before the first reflection (t < {:.4g} s); too few for the dispersion "
                              "map. Sample more often, or analyse the whole record (dispersion_before_reflection = false)",
                              data.source, nd, t_first));
    }
  }
  throw_if_stop_requested(stopped);
  r.dispersion_samples = nd;
  r.dispersion_end_time = data.time[nd - 1];
  r.dispersion = analysis::dispersion_map(std::span<const double>(data.signal).first(nd * nl), nd, nl, data.sample_interval,
                                          d, settings.dispersion);
  // the lattice's branch of the mode: P with k_n; S with (k_n + k_t) / 2 (exact without k_t; with
  // it, the branch the spins' coupling bends down at short wavelengths)
  const analysis::LatticeDispersion lattice{shear ? 0.5 * (data.stiffness + data.tangential_stiffness) : data.stiffness,
                                            th.particle_mass, d};
  r.analytic_frequency.resize(r.dispersion.wavenumbers);
  for (std::size_t m = 0; m < r.dispersion.wavenumbers; ++m) r.analytic_frequency[m] = lattice.frequency(r.dispersion.wavenumber[m]);
  r.lattice_frequency.resize(6 * r.dispersion.wavenumbers);
  r.lattice_kind.resize(6 * r.dispersion.wavenumbers);
  for (std::size_t m = 0; m < r.dispersion.wavenumbers; ++m) {
    const analysis::BranchesAt at = analysis::lattice_branches(crystal, r.dispersion.wavenumber[m]);
    for (std::size_t b = 0; b < 6; ++b) {
      r.lattice_frequency[6 * m + b] = data.packing_kind != "random" ? at.frequency[b] : std::nan("");  // (no lattice)
      r.lattice_kind[6 * m + b] = static_cast<std::int32_t>(at.kind[b]);
    }
  }
  throw_if_stop_requested(stopped);
  r.ridge = analysis::extract_ridge(r.dispersion, [&](double q) { return lattice.frequency(q); });
  double qmin = settings.ridge_q_min, qmax = settings.ridge_q_max;
  if (!(qmin > 0.0)) {
    qmin = 0.0;
    for (double q : r.dispersion.wavenumber)
      if (q > 0.0) { qmin = q; break; }
  }
  if (!(qmax > 0.0)) qmax = std::numbers::pi / (2.0 * d);
  r.ridge_summary = analysis::summarize_ridge(r.ridge, qmin, qmax * (1.0 + 1e-12));
  r.ridge_summary.q_max = qmax;
  return r;
}

AnalysisResult analyse_results(const std::filesystem::path& results_h5, const AnalysisSettings& settings) {
  return analyse(read_case_data(results_h5), settings);
}

}  // namespace granwave
