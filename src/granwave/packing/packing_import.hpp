#pragma once
// Packings from other programs, for `granwave run CASE --packing FILE`, and the LAMMPS data file
// of a granwave packing, for `granwave export-lammps`.
//
// Two foreign formats are read, both as SI units (m, kg/m^3: neither format carries units):
//   LAMMPS data   atom_style sphere: a title line, a header ("N atoms", "xlo xhi", "ylo yhi",
//                 "zlo zhi"; "xy xz yz" of a triclinic box is refused), then the sections
//                 "Atoms # sphere" (atom-ID atom-type diameter density x y z [ix iy iz]),
//                 optionally "Velocities" (must be zero: a wave run starts at rest), and
//                 "Molecules", "Masses", "Pair Coeffs", "PairIJ Coeffs" (ignored). Atoms are
//                 taken in the order of their IDs; the atom type and the image flags are ignored
//                 (granwave's forces use the minimum image). The box must be the case's.
//   table         one sphere a line, `x y z r [frozen]` (frozen 0 or 1; without the column the
//                 boundary layers are frozen), `#` starts a comment. The box is the case's.
// The format is told by content: the HDF5 signature is a granwave packing (packing_file.hpp), a
// header line "N atoms" before the first section a LAMMPS data file, text whose first line that is
// not a comment is a row of numbers a table; a name ending in .h5 or .hdf5, and anything else
// (binary or other text), is read as a granwave packing, whose reader says what the file is.
//
// Each sphere is put in the layer of the case's lattice nearest to its z: layer k sits at
// z = (k + 1/2) d (fcc_lattice.hpp), and a sphere more than d/4 away from every layer is refused.
// Masses follow from the case's density (core/sphere.hpp). The packing is then held to
// validate_packing (packing_file.hpp) like a granwave packing file. Every refusal names the file,
// its format, the line and the field, and the fix.
#include <filesystem>
#include <string>

#include "granwave/packing/packing.hpp"

namespace granwave {

struct Config;

enum class PackingFormat { Granwave, LammpsData, Table };

// "granwave packing (HDF5)", "LAMMPS data file (atom_style sphere)", "table (x y z r [frozen])"
std::string packing_format_name(PackingFormat format);

// The format of `file` by its content (and the .h5/.hdf5 extension). Throws Error when it cannot
// be read.
PackingFormat detect_packing_format(const std::filesystem::path& file);
// Whether the file starts with the HDF5 signature.
bool has_hdf5_signature(const std::filesystem::path& file);

// Reads a LAMMPS data file or a table as the packing of `config` (positions, radii, layers,
// frozen flags, the case's box), at rest and not relaxed. Throws Error with the line and fix.
Packing import_packing(const std::filesystem::path& file, const Config& config);
// The same from text (`name` labels the messages), in a given format (LammpsData or Table).
Packing import_packing_text(const std::string& text, PackingFormat format, const Config& config, const std::string& name);

// The LAMMPS data file (atom_style sphere) of a packing: every sphere as atom i + 1, type 1
// mobile and 2 frozen, diameter 2 r, the packing's density, positions and box with 17
// significant digits (read back bit for bit), and a Molecules section with molecule ID = layer + 2
// (for `fix property/atom mol`: the layers as chunks 1 .. layers + 2). `title` is the first line.
std::string lammps_data_text(const Packing& packing, const std::string& title);

}  // namespace granwave
