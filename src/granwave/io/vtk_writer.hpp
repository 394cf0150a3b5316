#pragma once
// Optional VTK output for ParaView: VTK XML UnstructuredGrid files (.vtu) and a ParaView
// collection (.pvd) that makes a time series of them. Every file is written atomically
// (io/atomic_file.hpp): a kill leaves the old file or the new one.
//
// Encoding of the .vtu files: the XML header names every array with format="appended" and its
// offset; the data follow in one <AppendedData encoding="raw"> block after a `_` marker, each
// array as a UInt64 byte count (header_type="UInt64") and then its values, little endian
// (byte_order="LittleEndian"), uncompressed: doubles as Float64, bit for bit. The FieldData
// (TimeValue, box_lo, box_hi) is a few ASCII numbers (17 significant digits) in the header.
//
//   particles .vtu  one point per particle (its centre [m]) and one VTK_VERTEX cell per point;
//                   PointData: id (Int64, the particle's index in the packing: the same particle
//                   has the same id in every frame and on every rank), radius [m], velocity [m/s]
//                   (3), stress [Pa] (9, row-major tensor, compression positive;
//                   probe/particle_stress.hpp), layer (Int32), frozen (UInt8).
//                   In ParaView: Glyph filter, sphere, scale by `radius` (scale factor 2: the
//                   glyph's size is a diameter), colour by `stress` or `velocity`.
//   contacts .vtu   the contact network: one VTK_LINE cell per pair with overlap > 0, from x_i to
//                   x_j + image; a pair across a periodic face gets its image point x_j + image as
//                   a point of its own (after the particle centres), so no line spans the box.
//                   PointData: radius [m], particle (Int64, the id of the particle a point stands
//                   for), image (UInt8, 1 for an image point). CellData: normal_force = |f . n|
//                   [N], force (3, the force on i [N]), overlap [m], periodic (UInt8, 1 across a
//                   face). In ParaView: Tube filter, radius or colour by `normal_force`.
//   .pvtu           under mpirun: each rank writes the piece of the particles it owns (no
//                   ghosts) as a .vtu of its own, NAME_r<rank>.vtu, and the root writes NAME.pvtu,
//                   a PUnstructuredGrid that lists the pieces (PPoints, PPointData, PCellData as in
//                   the pieces). Single-process runs write plain .vtu files.
//   .pvd            <DataSet timestep=t file=relative name/> per frame (.vtu or .pvtu).
// The .vtu files carry FieldData TimeValue (the simulated time [s]), which ParaView reads.
#include <array>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "granwave/contact/contact_list.hpp"
#include "granwave/core/box.hpp"
#include "granwave/core/particles.hpp"

namespace granwave {

struct System;
class Communicator;

// Which particles a file holds: the first `count` of them (the owned particles of a rank, before
// its ghosts; all of them by default), each with the id ids[p] (a rank's System::global_id; the
// index p when ids is empty).
struct VtkPiece {
  std::size_t count = std::numeric_limits<std::size_t>::max();
  std::span<const std::uint32_t> ids;
};

// stress: one tensor per particle (of `particles`, not only the piece's), or empty to leave the
// stress array out. Throws Error on a size mismatch or a file that cannot be written.
void write_particles_vtu(const std::filesystem::path& path, const Particles& particles,
                         const std::vector<std::array<double, 9>>& stress, double time, const VtkPiece& piece = {});

// The contacts (overlap > 0) of a snapshot (collect_contacts) whose first particle i is in the
// piece; an end j outside the piece (a ghost) gets a point of its own, as an image point does.
// The box is written as FieldData box_lo, box_hi. Throws Error when the snapshot names a particle
// outside `particles`.
void write_contacts_vtu(const std::filesystem::path& path, const Particles& particles, const ContactList& contacts,
                        const Box& box, double time = 0.0, const VtkPiece& piece = {});

// The .pvtu of pieces written by write_particles_vtu (with_stress: whether they hold the stress)
// or write_contacts_vtu; pieces: their file names relative to the .pvtu's folder.
void write_particles_pvtu(const std::filesystem::path& path, const std::vector<std::string>& pieces, bool with_stress);
void write_contacts_pvtu(const std::filesystem::path& path, const std::vector<std::string>& pieces);

// frames: (time [s], file name relative to the .pvd's folder), in the order given.
void write_pvd(const std::filesystem::path& path, const std::vector<std::pair<double, std::string>>& frames);

// ---------------------------------------------------------------------------------------------
// VTK frames during a wave run (granwave run --vtk-times ... --vtk-contacts T).
// ---------------------------------------------------------------------------------------------
struct VtkOptions {
  std::filesystem::path dir;       // output folder, e.g. OUT/vtk ("" : no VTK output)
  std::vector<double> times;       // particle frames [s]; 0 = the state just after the kick
  double contacts_time = -1.0;     // the contact-network frame [s]; < 0: none
  bool enabled() const { return !dir.empty() && (!times.empty() || contacts_time >= 0.0); }
};

// The particle-frame times of `--vtk-times LIST --vtk-every DT`: the listed times and 0, DT, 2 DT,
// ... up to duration (every = 0: none), sorted, duplicates removed. Throws Error for DT < 0 or a
// grid of more than 100000 frames.
std::vector<double> vtk_frame_times(std::vector<double> times, double every, double duration);

// Every time must lie in [0, duration] (duration of the wave run [s]); throws Error naming
// --vtk-times / --vtk-contacts and the allowed range otherwise. Call before the output folder is
// touched.
void check_vtk_options(const VtkOptions& options, double duration);

// Writes, into options.dir (created when needed):
//   particles_<nnnn>.vtu  one per frame (frame number from 0), at the step nearest each time
//   particles.pvd         the series so far: rewritten after every frame, so complete at any moment
//   contacts.vtu          the contact network at contacts_time
// Under mpirun (comm distributed; every rank calls at_step at every step, with its slab's system:
// owned particles, then ghosts): each rank writes particles_<nnnn>_r<rank>.vtu and
// contacts_r<rank>.vtu of its owned particles and the pairs whose lower global id it owns; the
// root writes particles_<nnnn>.pvtu and contacts.pvtu, which list them, and particles.pvd, which
// lists the .pvtu files. A rank that cannot write its piece stops every rank (Error).
// Times that round to the same step make one frame; the time written is step * dt. Per-particle
// stress with volume_per_particle (probe/particle_stress.hpp: particle_volume_share).
class VtkRecorder {
 public:
  VtkRecorder(VtkOptions options, double dt, double volume_per_particle, const Communicator* comm = nullptr);

  // Call with step 0 after the kick and then after every step (cheap when no frame is due).
  // Takes a contact snapshot when a frame is due (collect_contacts); system.contacts is left as it was.
  // Frames scheduled before `step` that were not written by this recorder (a resumed run) are
  // listed in the .pvd when their file (.vtu, or .pvtu of a run on several ranks) exists.
  void at_step(System& system, std::int64_t step);
  bool enabled() const { return options_.enabled(); }
  // at_step(system, step) would write something (it reads the state then).
  bool due(std::int64_t step) const;

  std::size_t frames_written() const { return written_; }
  const std::vector<std::pair<double, std::string>>& frames() const { return frames_; }

 private:
  void write_frame(System& system, const std::string& base, double t);
  void write_contacts(System& system, double t);
  // Under mpirun: every rank has written its piece `name_of(rank)` (else Error on every rank).
  template <class Name>
  void check_pieces(const std::string& failure, Name&& name_of) const;

  VtkOptions options_;
  const Communicator* comm_ = nullptr;  // null or one rank: single process
  double dt_ = 0.0, volume_per_particle_ = 0.0;
  std::vector<std::int64_t> steps_;  // particle frame steps, ascending, unique
  std::size_t next_ = 0;
  std::int64_t contacts_step_ = -1;
  bool contacts_done_ = false;
  std::size_t written_ = 0;
  std::vector<std::pair<double, std::string>> frames_;
};

}  // namespace granwave
