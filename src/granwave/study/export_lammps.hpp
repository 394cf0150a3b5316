#pragma once
// `granwave export-lammps DIR`: the packing of a granwave run and the LAMMPS input for the same
// wave run (units si, atom_style sphere, GRANULAR package), so that a user can run it in LAMMPS.
//
//   packing.data   the packing (packing/packing_import.hpp lammps_data_text): type 1 mobile, 2
//                  frozen, molecule ID = granwave layer + 2 (read with fix property/atom mol)
//   in.granwave    the input script: the case's contact law (linear: pair gran/hooke k 0 0 0 0 0;
//                  Hertz: pair granular hertz/material E 0 nu, tangential linear_nohistory 0 0 or
//                  mindlin NULL 0 mu, damping viscoelastic with a zero coefficient), fix nve/sphere
//                  on the mobile spheres (the frozen layers are not integrated and stay at rest),
//                  timestep = wave.time_step, neighbour skin = the case's, v_z = v0 for the
//                  mobile spheres of the excited layer, and every sample interval (step 0
//                  included) sigma_zz of every layer [Pa] (compression positive:
//                  -sum of compute stress/atom zz / (Lx Ly d)) into layer_sigma_zz.dat and the
//                  kinetic energy of the mobile spheres into energy.dat.
// Laws without a validated LAMMPS counterpart (damping, restitution, a linear tangential spring,
// rolling resistance) are refused with the key to change.
#include <string>

#include "granwave/io/config.hpp"
#include "granwave/packing/packing.hpp"

namespace granwave {

inline constexpr const char* kLammpsDataFile = "packing.data";
inline constexpr const char* kLammpsScriptFile = "in.granwave";
// The first bytes of each file (how `--force` recognises them as granwave's own).
inline constexpr const char* kLammpsDataHeader = "LAMMPS data file written by granwave export-lammps";
inline constexpr const char* kLammpsScriptHeader = "# granwave export-lammps:";

struct LammpsExport {
  std::string data;    // packing.data
  std::string script;  // in.granwave
};

// Throws Error naming the [contact] key when the case's law has no LAMMPS input here.
// `source` names where the packing came from (for the files' comments).
LammpsExport lammps_export(const Packing& packing, const Config& config, const std::string& source);

}  // namespace granwave
