#include "granwave/study/export_lammps.hpp"

#include <fmt/format.h>

#include "granwave/core/error.hpp"
#include "granwave/core/version.hpp"
#include "granwave/packing/packing_import.hpp"
#include "granwave/study/case_setup.hpp"

namespace granwave {

namespace {

std::string g17(double v) { return fmt::format("{:.17g}", v); }

// The pair style lines and a one-line description of the law, or an Error naming the key.
struct LammpsLaw {
  std::string commands;
  std::string description;
};

LammpsLaw lammps_law(const ContactConfig& k) {
  auto refuse = [&](const std::string& what) {
    throw Error(fmt::format("export-lammps: {} has no LAMMPS input here (the exported input covers the laws granwave is "
                            "checked against LAMMPS with: linear, Hertz, Hertz + Mindlin, undamped and without rolling "
                            "resistance; README, \"Contact laws\", names the LAMMPS keywords of the others)", what));
  };
  if (k.damping != 0.0) refuse(fmt::format("contact.damping = {:.6g} kg/s", k.damping));
  if (k.restitution != 1.0) refuse(fmt::format("contact.restitution = {:.6g}", k.restitution));
  if (k.rolling_stiffness != 0.0) refuse(fmt::format("contact.rolling_stiffness = {:.6g} N/m", k.rolling_stiffness));
  if (k.tangential == "linear") refuse("contact.tangential = \"linear\"");
  if (k.model == "linear" && k.tangential == "none") {
    return {fmt::format("variable        k index {}\n"
                        "# gran/hooke kn kt gamma_n gamma_t xmu dampflag: kt, gamma_t given as 0 (NULL would mean 2/7 kn, gamma_n/2);\n"
                        "# with xmu = 0 there is no tangential force\n"
                        "pair_style      gran/hooke ${{k}} 0.0 0.0 0.0 0.0 0\n"
                        "pair_coeff      * *\n", g17(k.stiffness)),
            fmt::format("linear normal spring f = k overlap, k = {:.6g} N/m (contact.stiffness)", k.stiffness)};
  }
  if (k.model == "hertz" && (k.tangential == "none" || k.tangential == "mindlin")) {
    const bool mindlin = k.tangential == "mindlin";
    const std::string tangential = mindlin ? "tangential mindlin NULL 0.0 ${mu}" : "tangential linear_nohistory 0.0 0.0";
    return {fmt::format("variable        E index {}\nvariable        nu index {}\n{}"
                        "# hertz/material E damping nu: f = (4/3) E* sqrt(R*) overlap^(3/2), 1/E* = 2 (1 - nu^2)/E; damping\n"
                        "# viscoelastic with coefficient 0 (no damping; Debian's LAMMPS has no 'damping none')\n"
                        "pair_style      granular\n"
                        "pair_coeff      * * hertz/material ${{E}} 0.0 ${{nu}} {} damping viscoelastic\n",
                        g17(k.youngs_modulus), g17(k.poisson_ratio),
                        mindlin ? fmt::format("variable        mu index {}\n", g17(k.friction)) : std::string(), tangential),
            fmt::format("Hertz normal law, E = {:.6g} Pa, nu = {:.6g}{}", k.youngs_modulus, k.poisson_ratio,
                        mindlin ? fmt::format(", Mindlin tangential law with friction mu = {:.6g}", k.friction) : "")};
  }
  refuse(fmt::format("contact.model = \"{}\" with contact.tangential = \"{}\"", k.model, k.tangential));
  return {};
}

}  // namespace

LammpsExport lammps_export(const Packing& packing, const Config& config, const std::string& source) {
  const LammpsLaw law = lammps_law(config.contact);
  if (config.wave.mode != "p") {
    throw Error(fmt::format("export-lammps: wave.mode = \"{}\" has no LAMMPS input here (the exported input kicks the "
                            "excited layer along z); export the case with wave.mode = \"p\"", config.wave.mode));
  }
  if (config.wave.pulse != "kick") {
    throw Error(fmt::format("export-lammps: wave.pulse = \"{}\" has no LAMMPS input here (the exported input gives the "
                            "excited layer a kick); export the case with wave.pulse = \"kick\"", config.wave.pulse));
  }
  if (!packing.box.periodic[0] || !packing.box.periodic[1]) {
    throw Error("export-lammps: the packing's box is not periodic along x and y; granwave's packings are");
  }
  const bool periodic_z = packing.box.periodic[2];
  const auto& p = packing.particles;
  bool equal_radii = true;
  for (std::size_t i = 1; i < p.size(); ++i) equal_radii = equal_radii && p.radius[i] == p.radius[0];
  const double volume = layer_geometry(packing).volume;  // Lx Ly d
  const std::int64_t steps = wave_steps(config), every = sample_every(config);

  LammpsExport out;
  out.data = lammps_data_text(
      packing, fmt::format("{} (granwave {}): case '{}', {} spheres, {} mobile layers; type 1 mobile, type 2 frozen; "
                           "molecule ID = granwave layer + 2; SI units (m, kg/m^3)",
                           kLammpsDataHeader, kVersion, config.name, p.size(), packing.layers));

  std::string s;
  s += fmt::format("{} the wave run of case '{}' in LAMMPS (granwave {}; units si, atom_style sphere, GRANULAR package)\n",
                   kLammpsScriptHeader, config.name, kVersion);
  s += fmt::format(
      "#\n"
      "#   cd THIS_FOLDER && lmp -in {} [-var out DIR] [-var steps N] [-var dump N] ...\n"
      "#\n"
      "# The packing {}: from {}, {} spheres, {} mobile layers{}, at rest.\n"
      "# Contact law: {}.\n"
      "# The frozen boundary layers (type 2) are not integrated and stay at rest (as fix setforce 0 0 0 with zero\n"
      "# velocity would hold them); fix nve/sphere moves the mobile spheres (type 1). At t = 0 every mobile sphere of\n"
      "# granwave layer ${{kicked}} gets v = (0, 0, ${{v0}}) m/s; then ${{steps}} steps of ${{dt}} s.\n"
      "#\n"
      "# Outputs, every ${{every}} steps from step 0 (granwave's samples), under ${{out}}/:\n"
      "#   layer_sigma_zz.dat  fix ave/time mode vector: for chunk c = granwave layer + 2 (chunk 1 and {} are the\n"
      "#                       frozen layers, which granwave does not record), sigma_zz [Pa], compression positive:\n"
      "#                       minus the chunk's sum of compute stress/atom (virial) zz over the layer volume\n"
      "#                       Lx Ly d = {} m^3. Compare with results.h5 /sigma_zz [sample][layer].\n"
      "#   energy.dat          step, translational and rotational kinetic energy of the mobile spheres [J]\n"
      "#   positions.dump      with -var dump N (N > 0): id x y z of every atom every N steps\n"
      "# {}\n\n",
      kLammpsScriptFile, kLammpsDataFile, source, p.size(), packing.layers,
      periodic_z ? ", periodic along z" : "; frozen layers -1 and packing.layers as type 2", law.description,
      packing.layers + 2, g17(volume),
      equal_radii ? "All radii are equal: LAMMPS's half-and-half split of each pair's virial is granwave's Love-Weber sum."
                  : "The radii differ: LAMMPS splits each pair's virial half-and-half, granwave gives each sphere the arm\n"
                    "# r - overlap/2, so the layer stresses differ (by up to a quarter of the signal for da = 2 delta); dump\n"
                    "# the positions (-var dump N) and evaluate granwave's sum on them, as bench/compare_lammps.py --stress positions does.");
  s += fmt::format(
      "variable        data index {}\n"
      "variable        out index .\n"
      "variable        steps index {}\n"
      "variable        dt index {}\n"
      "variable        every index {}\n"
      "variable        kicked index {}\n"
      "variable        v0 index {}\n"
      "variable        skin index {}\n"
      "variable        layer_volume index {}\n"
      "variable        dump index 0\n\n",
      kLammpsDataFile, steps, g17(config.wave.time_step), every, config.wave.excited_layer, g17(config.wave.velocity),
      g17(config.neighbours.skin * config.packing.radius), g17(volume));
  s += fmt::format(
      "units           si\n"
      "atom_style      sphere\n"
      "atom_modify     map array\n"
      "boundary        p p {}\n"
      "newton          on\n"
      "comm_modify     vel yes\n\n"
      "fix             layerprop all property/atom mol ghost yes\n"
      "read_data       ${{data}} fix layerprop NULL Molecules\n\n",
      periodic_z ? "p" : "f");
  s += law.commands;
  s += "\n"
       "neighbor        ${skin} bin\n"
       "neigh_modify    delay 0 every 1 check yes\n"
       "timestep        ${dt}\n\n"
       "group           mobile type 1\n"
       "group           frozen type 2\n"
       "variable        kicked_chunk equal ${kicked}+2\n"
       "group           kicked_all molecule ${kicked_chunk}\n"
       "group           kicked intersect kicked_all mobile\n\n"
       "velocity        frozen set 0.0 0.0 0.0 units box\n"
       "velocity        kicked set 0.0 0.0 ${v0} units box\n"
       "fix             integrate mobile nve/sphere\n\n"
       "compute         layers all chunk/atom molecule nchunk once ids once compress no\n"
       "compute         stress all stress/atom NULL virial\n"
       "variable        sigma_zz atom -c_stress[3]/${layer_volume}\n"
       "compute         layer_sigma_zz all reduce/chunk layers sum v_sigma_zz\n"
       "compute         ke_mobile mobile ke\n"
       "compute         rot_mobile mobile erotate/sphere\n\n"
       "fix             out_stress all ave/time ${every} 1 ${every} c_layer_sigma_zz mode vector &\n"
       "                file ${out}/layer_sigma_zz.dat format \" %.17g\"\n"
       "fix             out_energy all ave/time ${every} 1 ${every} c_ke_mobile c_rot_mobile &\n"
       "                file ${out}/energy.dat format \" %.17g\"\n"
       "if \"${dump} > 0\" then &\n"
       "  \"dump            positions all custom ${dump} ${out}/positions.dump id x y z\" &\n"
       "  \"dump_modify     positions sort id format float %.17g\"\n\n"
       "thermo_style    custom step time c_ke_mobile c_rot_mobile press\n"
       "thermo_modify   format float %.10g\n"
       "thermo          1000\n"
       "run             ${steps}\n";
  out.script = std::move(s);
  return out;
}

}  // namespace granwave
