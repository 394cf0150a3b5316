#include "granwave/io/results_file.hpp"

#include <fmt/format.h>

#include "granwave/core/error.hpp"
#include "granwave/core/version.hpp"
#include "granwave/io/atomic_file.hpp"
#include "granwave/io/hdf5_util.hpp"

namespace granwave {

namespace {

// The deflate level of one write, put back afterwards (also when the write throws).
struct DeflateLevel {
  int before = h5::deflate_level();
  explicit DeflateLevel(int level) { h5::set_deflate_level(level); }
  ~DeflateLevel() { h5::set_deflate_level(before); }
  DeflateLevel(const DeflateLevel&) = delete;
  DeflateLevel& operator=(const DeflateLevel&) = delete;
};

}  // namespace

void write_results(const std::filesystem::path& path, const Config& config, const WaveResult& r,
                   const std::string& packing_file) {
  const DeflateLevel level(config.output.deflate_level);  // [output] deflate_level (default 1)
  h5::write_file_atomically(path, "granwave-results", [&](H5::H5File& file) {
    h5::attribute(file, "name", config.name);
    h5::attribute(file, "config", to_toml(config));
    h5::attribute(file, "packing_file", packing_file);
    h5::attribute(file, "seed", config.packing.seed);
    h5::attribute(file, "polydispersity", config.packing.polydispersity);
    h5::attribute(file, "radius", config.packing.radius);
    h5::attribute(file, "packing_kind", config.packing.kind);  // fcc | random
    h5::attribute(file, "overlap", typical_overlap(config));  // the lattice's delta; a random packing's estimate
    h5::attribute(file, "density", config.packing.density);
    // the lattice contact's tangent stiffnesses (the linear law's k; Hertz: dF/ddelta at delta)
    h5::attribute(file, "stiffness", lattice_normal_stiffness(config));
    h5::attribute(file, "tangential_stiffness", lattice_tangential_stiffness(config));
    h5::attribute(file, "rolling_stiffness", lattice_rolling_stiffness(config));  // k_r (0: none)
    h5::attribute(file, "contact_law", contact_law(config).describe());
    h5::attribute(file, "velocity", config.wave.velocity);
    h5::attribute(file, "mode", config.wave.mode);    // the source's axis: "p" along z, "s" along x
    h5::attribute(file, "pulse", config.wave.pulse);  // kick | ricker | burst
    h5::attribute(file, "frequency", config.wave.frequency);
    h5::attribute(file, "excited_layer", static_cast<std::int64_t>(config.wave.excited_layer));
    h5::attribute(file, "time_step", r.time_step);
    h5::attribute(file, "sample_interval", r.sample_interval);
    h5::attribute(file, "steps", r.steps);
    h5::attribute(file, "layers", static_cast<std::int64_t>(r.recording.layers));
    h5::attribute(file, "layer_spacing", r.layer_spacing);
    h5::attribute(file, "sigma_zz0", r.sigma_zz0);
    h5::attribute(file, "coordination_number", r.coordination_number);
    h5::attribute(file, "elastic_energy0", r.elastic_energy0);
    h5::attribute(file, "injected_energy", r.injected_energy);
    h5::attribute(file, "stepping_seconds", r.stepping_seconds);
    h5::attribute(file, "output_seconds", r.output_seconds);
    h5::attribute(file, "mpi_ranks", static_cast<std::int64_t>(r.ranks));
    h5::attribute(file, "communication_seconds", r.communication_seconds);  // rank 0's, inside the stepping

    const auto& rec = r.recording;
    const hsize_t nt = rec.samples(), nl = static_cast<hsize_t>(rec.layers);
    h5::write(file, "time", rec.time, {nt});
    h5::write(file, "layer_z", r.layer_z, {nl});
    h5::write(file, "component", std::vector<std::int32_t>{0, 1, 2}, {3});  // the x, y, z axis (a dimension scale)
    // stress is the record; sigma_zz (its zz component, what most readers want) is kept too;
    // sigma_zz_scaled = sigma_zz / sigma_zz0 only on request ([output] derived = "all"): every
    // reader derives it where it is absent (docs/hdf5-layout.md, "Derived datasets").
    std::vector<double> szz(nt * nl);
    for (hsize_t t = 0; t < nt; ++t)
      for (hsize_t l = 0; l < nl; ++l) szz[t * nl + l] = rec.sigma_zz(t, static_cast<int>(l));
    h5::write(file, "sigma_zz", szz, {nt, nl});
    if (config.output.derived == "all") {
      std::vector<double> scaled(nt * nl);
      for (std::size_t k = 0; k < szz.size(); ++k) scaled[k] = szz[k] / r.sigma_zz0;
      h5::write(file, "sigma_zz_scaled", scaled, {nt, nl});
    }
    h5::write(file, "stress", rec.stress, {nt, nl, 3, 3});
    h5::write(file, "layer_velocity", rec.layer_velocity, {nt, nl, 3});
    if (!rec.layer_spin.empty()) h5::write(file, "layer_spin", rec.layer_spin, {nt, nl, 3});  // laws with torques
    h5::write(file, "layer_contacts", rec.contacts, {nt, nl});

    H5::Group energy = file.createGroup("energy");
    h5::write(energy, "kinetic", rec.kinetic, {nt});
    h5::write(energy, "elastic", rec.elastic, {nt});

    H5::Group eq = file.createGroup("equilibrium");
    h5::write(eq, "stress", std::vector<double>(r.mean_equilibrium_stress.begin(), r.mean_equilibrium_stress.end()), {3, 3});
    h5::write(eq, "layer_stress", r.equilibrium_stress, {nl, 3, 3});

    H5::Group net = file.createGroup("contacts");
    const hsize_t nc = r.network.branch.size();
    std::vector<double> branch(3 * nc);
    for (hsize_t c = 0; c < nc; ++c)
      for (int a = 0; a < 3; ++a) branch[3 * c + a] = r.network.branch[c][a];
    h5::write(net, "branch", branch, {nc, 3});
    h5::write(net, "weight", r.network.weight, {nc});
    h5::attribute(net, "stiffness", r.network.stiffness);
    if (!r.network.normal_stiffness.empty()) {
      h5::write(net, "normal_stiffness", r.network.normal_stiffness, {nc});
      h5::write(net, "tangential_stiffness", r.network.tangential_stiffness, {nc});
    }
    if (!r.network.first.empty()) {  // connectivity, for the relaxed moduli
      h5::write(net, "first", std::vector<std::int32_t>(r.network.first.begin(), r.network.first.end()), {nc});
      h5::write(net, "second", std::vector<std::int32_t>(r.network.second.begin(), r.network.second.end()), {nc});
      h5::write(net, "force", r.network.force, {nc});
      h5::write(net, "arm_first", r.network.arm_first, {nc});
      h5::write(net, "arm_second", r.network.arm_second, {nc});
      h5::write(net, "frozen", r.network.frozen, {r.network.frozen.size()});
    }
    h5::attribute(net, "volume", r.network.volume);
    h5::attribute(net, "mass", r.network.mass);
  });
}

}  // namespace granwave
