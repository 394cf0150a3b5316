#include "granwave/io/analysis_file.hpp"

#include <fmt/format.h>

#include "granwave/core/error.hpp"
#include "granwave/core/version.hpp"
#include "granwave/io/atomic_file.hpp"
#include "granwave/io/hdf5_util.hpp"

namespace granwave {

namespace {

using i64 = std::int64_t;

void write_fit(H5::Group& parent, const std::string& name, const analysis::SpeedFit& f, const std::vector<std::size_t>& layers) {
  H5::Group g = parent.createGroup(name);
  auto layer_of = [&](std::size_t entry) { return entry < layers.size() ? static_cast<i64>(layers[entry]) : i64{-1}; };
  h5::attribute(g, "ok", static_cast<i64>(f.ok));
  h5::attribute(g, "first", static_cast<i64>(f.first));
  h5::attribute(g, "last", static_cast<i64>(f.last));
  h5::attribute(g, "used", static_cast<i64>(f.used));
  h5::attribute(g, "speed", f.speed);
  h5::attribute(g, "speed_error", f.speed_error);
  h5::attribute(g, "intercept", f.intercept);
  h5::attribute(g, "rms_residual_position", f.rms_residual_position);
  h5::attribute(g, "max_residual_position", f.max_residual_position);
  h5::attribute(g, "max_residual_time", f.max_residual_time);
  h5::attribute(g, "max_residual_layer", f.ok ? layer_of(f.max_residual_entry) : i64{-1});
  h5::attribute(g, "median_step", f.median_step);
  h5::attribute(g, "step_detected", static_cast<i64>(f.step_detected));
  h5::attribute(g, "step_layer", f.step_detected ? layer_of(f.step_entry) : i64{-1});
  h5::attribute(g, "step_size", f.step_size);
  h5::write(g, "residual_time", f.residual_time, {f.residual_time.size()});
  std::vector<std::int32_t> step_layer;
  std::vector<double> step_size;
  for (const auto& s : f.steps) {
    step_layer.push_back(static_cast<std::int32_t>(layer_of(s.entry)));
    step_size.push_back(s.size);
  }
  H5::Group steps = g.createGroup("steps");
  h5::write(steps, "layer", step_layer, {step_layer.size()});
  h5::write(steps, "size", step_size, {step_size.size()});
}

}  // namespace

void write_analysis(const std::filesystem::path& path, const AnalysisResult& r) {
  h5::write_file_atomically(path, "granwave-analysis", [&](H5::H5File& file) {
    const auto& d = r.data;
    const hsize_t nl = d.layers;
    h5::attribute(file, "name", d.name);
    h5::attribute(file, "results_file", d.source);
    h5::attribute(file, "results_checksum", d.checksum);  // the results analysed: a stale analysis shows
    h5::attribute(file, "mode", d.mode);  // "p": the picks are on sigma_zz, "s": on sigma_xz
    h5::attribute(file, "layers", static_cast<i64>(d.layers));
    h5::attribute(file, "samples", static_cast<i64>(d.samples));
    h5::attribute(file, "excited_layer", static_cast<i64>(d.excited_layer));
    h5::attribute(file, "sample_interval", d.sample_interval);
    h5::attribute(file, "layer_spacing", d.layer_spacing);

    H5::Group set = file.createGroup("settings");
    const auto& s = r.settings;
    h5::attribute(set, "peak_fraction", s.picks.peak_fraction);
    h5::attribute(set, "prominence_fraction", s.picks.prominence_fraction);
    h5::attribute(set, "threshold_fraction", s.picks.threshold_fraction);
    h5::attribute(set, "noise_fraction", s.picks.noise_fraction);
    h5::attribute(set, "noise_floor", s.picks.noise_floor);
    h5::attribute(set, "fit_first", static_cast<i64>(s.fit.first));
    h5::attribute(set, "fit_last", static_cast<i64>(s.fit.last));
    h5::attribute(set, "jump_factor", s.fit.jump_factor);
    h5::attribute(set, "reflection_margin", s.reflection_margin);
    h5::attribute(set, "noise_multiple", s.noise_multiple);
    h5::attribute(set, "noise_min_layers", static_cast<i64>(s.noise_min_layers));
    h5::attribute(set, "time_window", static_cast<i64>(s.dispersion.time_window));
    h5::attribute(set, "dispersion_before_reflection", static_cast<i64>(s.dispersion_before_reflection));
    h5::attribute(set, "time_padding", static_cast<i64>(s.dispersion.time_padding));
    h5::attribute(set, "space_window", static_cast<i64>(s.dispersion.space_window));
    h5::attribute(set, "reference_layer", static_cast<i64>(s.track.reference_entry));
    h5::attribute(set, "track_max_gap", static_cast<i64>(s.track.max_gap));
    h5::attribute(set, "track_tolerance_steps", s.track.tolerance_steps);
    h5::attribute(set, "track_min_height_ratio", s.track.min_height_ratio);
    h5::attribute(set, "lobe_threshold_fraction", s.track.threshold_fraction);
    h5::attribute(set, "gate_margin", s.track.gate_margin);
    h5::attribute(set, "front_fraction", s.track.front_fraction);
    h5::attribute(set, "attenuation_window", s.attenuation.window);
    h5::attribute(set, "cutoff_db", s.attenuation.cutoff_db);
    h5::attribute(set, "lobe_fit_first", static_cast<i64>(s.lobe_fit.first));
    h5::attribute(set, "lobe_fit_last", static_cast<i64>(s.lobe_fit.last));

    h5::write(file, "layer_z", d.layer_z, {nl});
    h5::write(file, "rest_sigma_zz", d.rest_sigma_zz, {nl});
    h5::write(file, "distance", r.distance, {nl});
    h5::write(file, "t_reflect", r.t_reflect, {nl});

    H5::Group picks = file.createGroup("picks");
    h5::attribute(picks, "noise_level", r.noise_level);
    h5::attribute(picks, "noise_floor", r.noise_floor);
    std::vector<double> pt(nl), ph(nl), tt(nl), qt(nl), qh(nl), mc(nl), nf(nl);
    std::vector<std::uint8_t> pf(nl), tf(nl), qf(nl);
    for (hsize_t l = 0; l < nl; ++l) {
      const auto& p = r.picks[l];
      pt[l] = p.peak_time, ph[l] = p.peak_height, tt[l] = p.threshold_time, qt[l] = p.precursor_time;
      qh[l] = p.precursor_height, mc[l] = p.max_compression, nf[l] = p.noise_floor;
      pf[l] = p.peak_found, tf[l] = p.threshold_found, qf[l] = p.precursor_found;
    }
    h5::write(picks, "peak_time", pt, {nl});
    h5::write(picks, "peak_height", ph, {nl});
    h5::write(picks, "peak_found", pf, {nl});
    h5::write(picks, "threshold_time", tt, {nl});
    h5::write(picks, "threshold_found", tf, {nl});
    h5::write(picks, "precursor_time", qt, {nl});
    h5::write(picks, "precursor_height", qh, {nl});
    h5::write(picks, "precursor_found", qf, {nl});
    h5::write(picks, "max_compression", mc, {nl});
    h5::write(picks, "noise_floor", nf, {nl});
    // the tracked main lobe, its flank and the front, per layer (status 3: not on the fit path)
    h5::write(picks, "earliest", r.earliest, {nl});
    h5::attribute(picks, "gated_picks", static_cast<i64>(r.gated_picks));
    h5::attribute(picks, "reference_layer", r.tracked.tracked ? static_cast<i64>(r.fit_layers.at(r.tracked.reference)) : i64{-1});
    h5::attribute(picks, "not_reached", static_cast<i64>(r.tracked.not_reached));
    h5::attribute(picks, "lost", static_cast<i64>(r.tracked.lost));
    std::vector<double> lt(nl, analysis::TrackedPicks::nan), lh = lt, lq = lt, ft = lt;
    std::vector<std::uint8_t> ls(nl, 3);
    for (std::size_t i = 0; i < r.fit_layers.size() && i < r.tracked.lobe_time.size(); ++i) {
      const std::size_t l = r.fit_layers[i];
      lt[l] = r.tracked.lobe_time[i], lh[l] = r.tracked.lobe_height[i], lq[l] = r.tracked.threshold_time[i];
      ft[l] = r.front_time.at(i), ls[l] = static_cast<std::uint8_t>(r.tracked.lobe_status[i]);
    }
    h5::write(picks, "main_lobe_time", lt, {nl});
    h5::write(picks, "main_lobe_height", lh, {nl});
    h5::write(picks, "main_lobe_status", ls, {nl});
    h5::write(picks, "lobe_threshold_time", lq, {nl});
    h5::write(picks, "front_time", ft, {nl});

    H5::Group speed = file.createGroup("speed");
    std::vector<std::int32_t> fit_layers(r.fit_layers.begin(), r.fit_layers.end());
    h5::write(speed, "fit_layers", fit_layers, {fit_layers.size()});
    write_fit(speed, "peak", r.peak_fit, r.fit_layers);
    write_fit(speed, "threshold", r.threshold_fit, r.fit_layers);
    write_fit(speed, "precursor", r.precursor_fit, r.fit_layers);
    write_fit(speed, "main_lobe", r.lobe_fit, r.fit_layers);
    write_fit(speed, "front", r.front_fit, r.fit_layers);
    write_fit(speed, "lobe_threshold", r.lobe_threshold_fit, r.fit_layers);

    H5::Group th = file.createGroup("theory");
    const auto& t = r.theory;
    h5::attribute(th, "density", t.tensor.density);
    h5::attribute(th, "volume", t.tensor.volume);
    h5::attribute(th, "mass", t.tensor.mass);
    h5::attribute(th, "contacts", static_cast<i64>(t.tensor.contacts));
    h5::attribute(th, "p_speed_z", t.p_speed_z);
    h5::attribute(th, "s_speed_zx", t.s_speed_zx);
    h5::attribute(th, "mode_speed", t.mode_speed);  // the analysed mode's: p_speed_z or s_speed_zx
    h5::attribute(th, "lattice_spacing", t.lattice_spacing);
    h5::attribute(th, "particle_mass", t.particle_mass);
    h5::attribute(th, "lattice_speed", t.lattice_speed);
    h5::attribute(th, "reflection_speed", t.reflection_speed);
    h5::attribute(th, "fastest_speed", t.fastest_speed);
    h5::attribute(th, "rotational_gap_frequency", t.rotational_gap_frequency);
    h5::attribute(th, "major_asymmetry", t.major_asymmetry);
    h5::attribute(th, "minor_asymmetry", t.minor_asymmetry);
    h5::write(th, "stiffness", std::vector<double>(t.tensor.c.begin(), t.tensor.c.end()), {3, 3, 3, 3});
    h5::write(th, "voigt", std::vector<double>(t.voigt.begin(), t.voigt.end()), {6, 6});
    std::vector<double> dir, spd, pol;
    for (const auto& w : t.christoffel) {
      dir.insert(dir.end(), w.direction.begin(), w.direction.end());
      spd.insert(spd.end(), {w.p, w.s_fast, w.s_slow});
      pol.insert(pol.end(), w.p_polarisation.begin(), w.p_polarisation.end());
    }
    H5::Group ch = th.createGroup("christoffel");
    h5::write(ch, "direction", dir, {3, 3});
    h5::write(ch, "speed", spd, {3, 3});
    h5::write(ch, "p_polarisation", pol, {3, 3});
    // the relaxed (non-affine) moduli beside the affine ones with the stress term
    H5::Group rel = th.createGroup("relaxed");
    h5::attribute(rel, "computed", static_cast<i64>(t.relaxed.computed));
    h5::attribute(rel, "why_not", t.relaxed.why_not);
    h5::attribute(rel, "particles", static_cast<i64>(t.relaxed.particles));
    h5::attribute(rel, "rattlers", static_cast<i64>(t.relaxed.rattlers));
    h5::attribute(rel, "dofs", static_cast<i64>(t.relaxed.dofs));
    h5::attribute(rel, "residual", t.relaxed.residual);
    h5::attribute(rel, "p_speed_z", t.p_speed_z_relaxed);
    h5::attribute(rel, "p_speed_z_born", t.p_speed_z_born);
    h5::attribute(rel, "s_speed_zx", t.s_speed_zx_relaxed);
    h5::attribute(rel, "stress_term_share", t.stress_term_share);
    h5::write(rel, "stiffness", std::vector<double>(t.relaxed.relaxed.begin(), t.relaxed.relaxed.end()), {3, 3, 3, 3});
    h5::write(rel, "born_stiffness", std::vector<double>(t.relaxed.affine.begin(), t.relaxed.affine.end()), {3, 3, 3, 3});
    h5::write(rel, "stress_term", std::vector<double>(t.relaxed.stress_term.begin(), t.relaxed.stress_term.end()), {3, 3, 3, 3});
    std::vector<double> rspd;
    for (const auto& w : t.christoffel_relaxed) rspd.insert(rspd.end(), {w.p, w.s_fast, w.s_slow});
    h5::write(rel, "christoffel_speed", rspd, {3, 3});

    // the main pulse's spectra: attenuation, cut-off frequency, band peaks (per layer: NaN off the fit path)
    const auto& at = r.attenuation;
    H5::Group att = file.createGroup("attenuation");
    h5::attribute(att, "window", at.window);
    h5::attribute(att, "why_not", at.why_not);
    h5::attribute(att, "speed", at.speed);
    h5::attribute(att, "used", static_cast<i64>(at.used));
    h5::attribute(att, "alpha_10khz", r.alpha_10khz);
    h5::attribute(att, "cutoff_db", s.attenuation.cutoff_db);
    h5::attribute(att, "reference_max_frequency", s.attenuation.reference_max_frequency);
    h5::write(att, "frequency", at.frequency, {at.frequencies});
    h5::write(att, "alpha", at.alpha, {at.frequencies});
    h5::write(att, "alpha_error", at.alpha_error, {at.frequencies});
    h5::write(att, "q", at.q, {at.frequencies});
    h5::write(att, "amplitude", at.amplitude, {at.entries, at.frequencies});
    const std::size_t nb = s.attenuation.bands.size();
    std::vector<double> cutoff(nl, analysis::TrackedPicks::nan), peaks(nl * nb, analysis::TrackedPicks::nan), bands;
    for (std::size_t i = 0; i < r.fit_layers.size() && i < at.entries; ++i) {
      cutoff[r.fit_layers[i]] = at.cutoff_frequency[i];
      for (std::size_t b = 0; b < nb; ++b) peaks[r.fit_layers[i] * nb + b] = at.band_peak[i * nb + b];
    }
    for (const auto& b : s.attenuation.bands) bands.insert(bands.end(), {b[0], b[1]});
    h5::write(att, "cutoff_frequency", cutoff, {nl});
    h5::write(att, "bands", bands, {nb, 2});
    h5::write(att, "band_peak", peaks, {nl, nb});

    if (r.contacts.available) {
      const auto& cc = r.contacts;
      H5::Group ch = file.createGroup("contact_changes");
      h5::attribute(ch, "rest_total", cc.rest_total);
      h5::attribute(ch, "opened_max_total", cc.opened_max_total);
      h5::attribute(ch, "reclosed_total", cc.reclosed_total);
      h5::write(ch, "rest", cc.rest, {nl});
      h5::write(ch, "opened_max", cc.opened_max, {nl});
      h5::write(ch, "open_at_end", cc.open_at_end, {nl});
      h5::write(ch, "open_total", cc.open_total, {cc.open_total.size()});
    }

    H5::Group sp = file.createGroup("spectra");
    const hsize_t nfs = r.spectra.frequencies;
    h5::write(sp, "frequency", r.spectra.frequency, {nfs});
    h5::write(sp, "amplitude", r.spectra.amplitude, {nfs, nl});
    h5::write(sp, "power", r.spectra.power, {nfs, nl});

    H5::Group dm = file.createGroup("dispersion");
    const hsize_t nfd = r.dispersion.frequencies, nq = r.dispersion.wavenumbers;
    h5::attribute(dm, "time_padding", static_cast<i64>(r.dispersion.time_padding));
    h5::attribute(dm, "samples", static_cast<i64>(r.dispersion_samples));
    h5::attribute(dm, "end_time", r.dispersion_end_time);
    h5::write(dm, "frequency", r.dispersion.frequency, {nfd});
    h5::write(dm, "wavenumber", r.dispersion.wavenumber, {nq});
    h5::write(dm, "amplitude", r.dispersion.amplitude, {nfd, nq});
    h5::write(dm, "analytic_frequency", r.analytic_frequency, {nq});
    h5::write(dm, "lattice_frequency", r.lattice_frequency, {nq, 6});
    h5::write(dm, "lattice_kind", r.lattice_kind, {nq, 6});
    H5::Group rg = dm.createGroup("ridge");
    h5::write(rg, "frequency", r.ridge.frequency, {nq});
    h5::write(rg, "amplitude", r.ridge.amplitude, {nq});
    h5::write(rg, "relative_deviation", r.ridge.relative_deviation, {nq});
    h5::write(rg, "valid", r.ridge.valid, {nq});
    const auto& rs = r.ridge_summary;
    h5::attribute(rg, "q_min", rs.q_min);
    h5::attribute(rg, "q_max", rs.q_max);
    h5::attribute(rg, "points", static_cast<i64>(rs.points));
    h5::attribute(rg, "mean_abs_deviation", rs.mean_abs_deviation);
    h5::attribute(rg, "max_abs_deviation", rs.max_abs_deviation);
    h5::attribute(rg, "q_at_max", rs.q_at_max);
  });
}

}  // namespace granwave
