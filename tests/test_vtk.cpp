// VTK output (io/vtk_writer.hpp) and per-particle stress (probe/particle_stress.hpp): the stress
// of the monodisperse lattice against its closed form, the particle stresses of a layer against
// the force pass's layer stress, and the .vtu / .pvd files against Python's XML parser.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <map>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include "granwave/core/error.hpp"
#include "granwave/core/lattice.hpp"
#include "granwave/io/vtk_writer.hpp"
#include "granwave/probe/particle_stress.hpp"
#include "granwave/study/case_setup.hpp"
#include "test_support.hpp"
#include "vtk_reader.hpp"

using namespace granwave;
namespace fs = std::filesystem;

namespace {

constexpr const char* kPython = "/usr/bin/python3";

// Checks .vtu and .pvd files with xml.etree; exit status 0 when every check passes.
//   particles FILE NPOINTS
//   contacts FILE NPOINTS NCELLS MAX_LINE_LENGTH
//   pvd FILE NFRAMES
constexpr const char* kChecker = R"PY(
import math, os, struct, sys
import xml.etree.ElementTree as ET

errors = []
def need(cond, msg):
    if not cond:
        errors.append(msg)
    return cond

def arrays(parent):
    return {} if parent is None else {da.get("Name"): da for da in parent.findall("DataArray")}

# A .vtu with raw appended data is not XML past <AppendedData>: the header is parsed as XML and
# each appended array read at its offset (a UInt64 byte count, then the values).
FORMATS = {"Float64": "d", "Int64": "q", "Int32": "i", "UInt8": "B"}
APPENDED = {}
def parse(path):
    raw = open(path, "rb").read()
    at = raw.find(b"<AppendedData")
    if at < 0:
        APPENDED[path] = None
        return ET.fromstring(raw)
    head = raw[:at] + b"</VTKFile>\n"
    tag_end = raw.index(b">", at)
    need(b'encoding="raw"' in raw[at:tag_end], f"{path}: AppendedData is not raw")
    APPENDED[path] = (raw, raw.index(b"_", tag_end) + 1)
    return ET.fromstring(head)

def values(path, da, count, conv=float):
    comps = int(da.get("NumberOfComponents", "1"))
    if da.get("format") == "appended":
        raw, start = APPENDED[path]
        off = start + int(da.get("offset"))
        nbytes = struct.unpack_from("<Q", raw, off)[0]
        code = FORMATS[da.get("type")]
        n = nbytes // struct.calcsize(code)
        need(n * struct.calcsize(code) == nbytes, f"{path}: {da.get('Name')}: {nbytes} bytes is not whole values")
        vals = list(struct.unpack_from("<%d%s" % (n, code), raw, off + 8))
    else:
        need(da.get("format") == "ascii", f"{path}: {da.get('Name')} is neither ascii nor appended")
        vals = (da.text or "").split()
    need(len(vals) == comps * count,
         f"{path}: {da.get('Name')} has {len(vals)} values, expected {comps} x {count}")
    return [conv(v) for v in vals], comps

def check_vtu(path, npoints, ncells, cell_type, per_cell, point_arrays, cell_arrays):
    root = parse(path)
    need(root.get("header_type") == "UInt64" and root.get("byte_order") == "LittleEndian",
         f"{path}: header_type {root.get('header_type')}, byte_order {root.get('byte_order')}")
    need(root.tag == "VTKFile" and root.get("type") == "UnstructuredGrid", f"{path}: not an UnstructuredGrid")
    piece = root.find("UnstructuredGrid/Piece")
    if not need(piece is not None, f"{path}: no Piece"):
        return None
    n, c = int(piece.get("NumberOfPoints")), int(piece.get("NumberOfCells"))
    need(n == npoints, f"{path}: NumberOfPoints {n}, expected {npoints}")
    need(c == ncells, f"{path}: NumberOfCells {c}, expected {ncells}")
    fd = arrays(root.find("UnstructuredGrid/FieldData"))
    if need("TimeValue" in fd, f"{path}: no FieldData TimeValue"):
        t, _ = values(path, fd["TimeValue"], 1)
        need(math.isfinite(t[0]), f"{path}: TimeValue {t}")
    pts = arrays(piece.find("Points"))
    xyz = None
    if need(len(pts) == 1, f"{path}: Points holds {len(pts)} arrays"):
        da = list(pts.values())[0]
        need(da.get("NumberOfComponents") == "3", f"{path}: Points are not 3-vectors")
        xyz, _ = values(path, da, n)
    for section, count, expected in (("PointData", n, point_arrays), ("CellData", c, cell_arrays)):
        found = arrays(piece.find(section))
        for name, comps in expected.items():
            if need(name in found, f"{path}: no {section} {name}"):
                need(found[name].get("NumberOfComponents") == str(comps),
                     f"{path}: {name} has {found[name].get('NumberOfComponents')} components, expected {comps}")
        for da in found.values():  # every array, expected or not: components x count values
            conv = float if da.get("type", "").startswith("Float") else int
            vals, _ = values(path, da, count, conv)
            if conv is float:
                need(all(math.isfinite(v) for v in vals), f"{path}: {da.get('Name')} holds non-finite values")
    cells = arrays(piece.find("Cells"))
    if not need(set(cells) == {"connectivity", "offsets", "types"}, f"{path}: Cells arrays {sorted(cells)}"):
        return None
    conn, _ = values(path, cells["connectivity"], c * per_cell, int)
    offs, _ = values(path, cells["offsets"], c, int)
    types, _ = values(path, cells["types"], c, int)
    need(offs == [per_cell * (k + 1) for k in range(c)], f"{path}: offsets are not {per_cell}, {2 * per_cell}, ...")
    need(all(t == cell_type for t in types), f"{path}: cell types other than {cell_type}")
    need(all(0 <= q < n for q in conn), f"{path}: connectivity outside the points")
    return xyz, conn

def main(argv):
    kind, path = argv[1], argv[2]
    if kind == "particles":
        n = int(argv[3])
        check_vtu(path, n, n, 1, 1,
                  {"id": 1, "radius": 1, "velocity": 3, "stress": 9, "layer": 1, "frozen": 1}, {})
    elif kind == "contacts":
        npoints, ncells, max_len = int(argv[3]), int(argv[4]), float(argv[5])
        r = check_vtu(path, npoints, ncells, 3, 2, {"radius": 1, "particle": 1, "image": 1},
                      {"normal_force": 1, "force": 3, "overlap": 1, "periodic": 1})
        if r and r[0] is not None:
            xyz, conn = r[0], r[1]
            longest = 0.0
            for k in range(0, len(conn), 2):
                a, b = conn[k], conn[k + 1]
                longest = max(longest, math.dist(xyz[3 * a:3 * a + 3], xyz[3 * b:3 * b + 3]))
            need(longest <= max_len, f"{path}: a contact line is {longest} m long (> {max_len}): it spans the box")
    elif kind == "pvd":
        nframes = int(argv[3])
        root = ET.parse(path).getroot()
        need(root.tag == "VTKFile" and root.get("type") == "Collection", f"{path}: not a Collection")
        sets = root.findall("Collection/DataSet")
        need(len(sets) == nframes, f"{path}: {len(sets)} DataSets, expected {nframes}")
        times = [float(d.get("timestep")) for d in sets]
        need(times == sorted(times), f"{path}: timesteps not ascending: {times}")
        for d in sets:
            f = os.path.join(os.path.dirname(path), d.get("file"))
            need(os.path.isfile(f), f"{path}: DataSet file {f} missing")
            if os.path.isfile(f):
                parse(f)
    else:
        errors.append(f"unknown kind {kind}")
    for e in errors:
        print("FAIL", e)
    return 1 if errors else 0

sys.exit(main(sys.argv))
)PY";

class TempDir {
 public:
  explicit TempDir(const std::string& tag)
      : path_(fs::temp_directory_path() / ("granwave-vtk-" + tag + "-" + std::to_string(::getpid()))) {
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() {
    if (!::testing::Test::HasFailure()) fs::remove_all(path_);
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

bool have_python() { return fs::exists(kPython); }

// Runs the checker; returns its output, empty when every check passed (status 0).
std::string run_checker(const fs::path& dir, const std::string& args) {
  const fs::path script = dir / "check_vtk.py";
  if (!fs::exists(script)) std::ofstream(script) << kChecker;
  const fs::path log = dir / "check_vtk.log";
  const std::string command = std::string(kPython) + " " + script.string() + " " + args + " > " + log.string() + " 2>&1";
  const int status = std::system(command.c_str());
  std::ifstream in(log);
  std::stringstream text;
  text << in.rdbuf();
  return status == 0 ? std::string() : "checker (" + args + ") exit " + std::to_string(status) + ":\n" + text.str();
}

std::string read_file(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

long attribute(const std::string& xml, const std::string& name) {
  std::smatch m;
  if (!std::regex_search(xml, m, std::regex(name + "=\"([0-9]+)\""))) return -1;
  return std::stol(m[1]);
}

std::size_t touching(const ContactList& c) {
  std::size_t n = 0;
  for (double o : c.overlap) n += o > 0.0;
  return n;
}

std::size_t periodic(const ContactList& c) {
  std::size_t n = 0;
  for (std::size_t k = 0; k < c.size(); ++k) n += c.overlap[k] > 0.0 && norm2(c.image[k]) > 0.0;
  return n;
}

struct Lattice {
  Config config;
  Packing packing;
  System system;
  double volume_per_particle = 0.0;
};

Lattice lattice(int layers, double polydispersity) {
  Lattice l;
  l.config = test::small_case(layers, polydispersity);
  l.packing = build_packing(l.config);
  l.system = make_system(l.packing, l.config);
  prepare_forces(l.system, 1e-7);
  const std::size_t per_layer = static_cast<std::size_t>(l.config.packing.nx) * l.config.packing.ny;
  l.volume_per_particle = particle_volume_share(l.packing.box, l.packing.layer_spacing, per_layer);
  return l;
}

}  // namespace

TEST(Vtk, ParticleStressOfTheMonodisperseLatticeIsTheClosedForm) {
  Lattice l = lattice(20, 0.0);
  const double k = l.config.contact.stiffness, delta = l.config.packing.overlap();
  const double spacing = lattice_branch_length(l.config.packing.radius, delta);
  const double sigma_zz0 = 2.0 * std::sqrt(2.0) * k * delta / (spacing * spacing);
  // the layer-volume share of the lattice: l^2 d = l^3 / sqrt(2)
  EXPECT_NEAR(l.volume_per_particle / (spacing * spacing * spacing / std::sqrt(2.0)), 1.0, 1e-12);
  const auto stress = particle_stress(l.system.particles, l.system.contacts, l.volume_per_particle);
  const auto force_sum = contact_force_sum(l.system.particles, l.system.contacts);
  ASSERT_EQ(stress.size(), l.system.particles.size());
  ASSERT_EQ(force_sum.size(), l.system.particles.size());
  int mobile = 0;
  for (std::size_t p = 0; p < stress.size(); ++p) {
    if (l.system.particles.frozen[p]) continue;
    ++mobile;
    const auto& s = stress[p];
    ASSERT_NEAR(s[8] / sigma_zz0, 1.0, 1e-9) << "particle " << p;
    // in-layer contacts carry xx and yy as well: 4 in-layer (n_x^2 = 1 for two of them) and 8
    // between layers (n_x^2 = 1/4): sigma_xx = sigma_yy = sigma_zz
    EXPECT_NEAR(s[0] / sigma_zz0, 1.0, 1e-9) << "particle " << p;
    EXPECT_NEAR(s[4] / sigma_zz0, 1.0, 1e-9) << "particle " << p;
    for (int c : {1, 2, 3, 5, 6, 7}) EXPECT_NEAR(s[c] / sigma_zz0, 0.0, 1e-9) << "particle " << p << " component " << c;
    EXPECT_NEAR(force_sum[p] / (12.0 * k * delta), 1.0, 1e-9) << "particle " << p;
  }
  EXPECT_EQ(mobile, 16 * 20);
}

TEST(Vtk, ParticleStressesOfALayerAddUpToTheLayerStressOfTheForcePass) {
  // Polydisperse and not relaxed: forces of every size and direction, the same convention.
  const Config config = test::small_case(10, 2.0);
  const Packing packing = build_packing(config);
  System s = make_system(packing, config);
  ForceSample sample;
  sample.geometry = layer_geometry(packing);
  prepare_forces(s, 1e-7, &sample);
  const double vpp = particle_volume_share(packing.box, packing.layer_spacing, 16);
  const auto stress = particle_stress(s.particles, s.contacts, vpp);
  std::vector<double> sum(9 * sample.geometry.layers, 0.0);
  for (std::size_t p = 0; p < stress.size(); ++p) {
    const int layer = s.particles.layer[p];
    if (s.particles.frozen[p] || layer < 0 || layer >= sample.geometry.layers) continue;
    for (int c = 0; c < 9; ++c) sum[9 * layer + c] += stress[p][c] / 16.0;  // mean over the layer
  }
  double scale = 0.0;
  for (double v : sample.layer_stress) scale = std::max(scale, std::abs(v));
  ASSERT_GT(scale, 0.0);
  for (std::size_t c = 0; c < sum.size(); ++c) EXPECT_NEAR(sum[c], sample.layer_stress[c], 1e-12 * scale) << "entry " << c;
}

TEST(Vtk, BadArgumentsAreRefused) {
  Lattice l = lattice(4, 0.0);
  EXPECT_THROW(particle_stress(l.system.particles, l.system.contacts, 0.0), Error);
  EXPECT_THROW(particle_stress(l.system.particles, l.system.contacts, -1.0), Error);
  ContactList wrong = l.system.contacts;
  wrong.j[0] = static_cast<std::uint32_t>(l.system.particles.size());
  EXPECT_THROW(particle_stress(l.system.particles, wrong, 1.0), Error);
  EXPECT_THROW(contact_force_sum(l.system.particles, wrong), Error);
  TempDir dir("bad");
  std::vector<std::array<double, 9>> short_stress(3);
  EXPECT_THROW(write_particles_vtu(dir.path() / "p.vtu", l.system.particles, short_stress, 0.0), Error);
  EXPECT_FALSE(fs::exists(dir.path() / "p.vtu"));
  VtkOptions options;
  options.dir = dir.path();
  options.times = {0.0, 2e-3};
  EXPECT_THROW(check_vtk_options(options, 1e-3), Error);
  options.times = {-1e-6};
  EXPECT_THROW(check_vtk_options(options, 1e-3), Error);
  options.times = {0.0, 1e-3};
  EXPECT_NO_THROW(check_vtk_options(options, 1e-3));
  options.contacts_time = 5e-3;
  EXPECT_THROW(check_vtk_options(options, 1e-3), Error);
  EXPECT_THROW(vtk_frame_times({}, -1e-4, 1e-3), Error);
  EXPECT_THROW(vtk_frame_times({}, 1e-12, 1e-3), Error);
}

TEST(Vtk, FrameTimesMergeTheListAndTheGrid) {
  EXPECT_EQ(vtk_frame_times({3e-4, 1e-4}, 0.0, 1e-3), (std::vector<double>{1e-4, 3e-4}));
  const auto t = vtk_frame_times({2.5e-4, 5e-4}, 2.5e-4, 1e-3);
  ASSERT_EQ(t.size(), 5u);  // 0, 2.5e-4 (listed too), 5e-4 (listed too), 7.5e-4, 1e-3
  EXPECT_EQ(t.front(), 0.0);
  EXPECT_DOUBLE_EQ(t.back(), 1e-3);
}

TEST(Vtk, FilesParseWithPythonsXmlParserWithConsistentSizes) {
  // Polydisperse: pairs across the periodic faces with unequal radii.
  Lattice l = lattice(6, 2.0);
  const auto& p = l.system.particles;
  const auto stress = particle_stress(p, l.system.contacts, l.volume_per_particle);
  TempDir dir("files");
  const fs::path particles = dir.path() / "particles_0000.vtu", contacts = dir.path() / "contacts.vtu";
  const fs::path pvd = dir.path() / "particles.pvd";
  write_particles_vtu(particles, p, stress, 0.0);
  write_particles_vtu(dir.path() / "particles_0001.vtu", p, stress, 1.25e-5);
  write_contacts_vtu(contacts, p, l.system.contacts, l.system.box, 0.0);
  write_pvd(pvd, {{0.0, "particles_0000.vtu"}, {1.25e-5, "particles_0001.vtu"}});
  for (const auto& e : fs::directory_iterator(dir.path()))
    EXPECT_EQ(e.path().string().find(".tmp-"), std::string::npos) << "temporary file left: " << e.path();

  // C++ side: sizes in the headers, and the doubles come back exactly (binary Float64).
  const test::VtkFile pfile = test::read_vtk(particles.string()), cfile = test::read_vtk(contacts.string());
  EXPECT_EQ(pfile.points, static_cast<long>(p.size()));
  EXPECT_EQ(pfile.cells, static_cast<long>(p.size()));
  const std::size_t lines = touching(l.system.contacts), images = periodic(l.system.contacts);
  EXPECT_GT(images, 0u);
  EXPECT_EQ(cfile.cells, static_cast<long>(lines)) << "one line per contact";
  EXPECT_EQ(cfile.points, static_cast<long>(p.size() + images)) << "one image point per periodic pair";
  {
    const std::vector<double> xyz = pfile.at("Points/Points").doubles();
    ASSERT_EQ(xyz.size(), 3 * p.size());
    for (std::size_t q = 0; q < 5; ++q) {
      EXPECT_EQ(xyz[3 * q], p.position[q].x);
      EXPECT_EQ(xyz[3 * q + 1], p.position[q].y);
      EXPECT_EQ(xyz[3 * q + 2], p.position[q].z);
    }
  }

  if (!have_python()) GTEST_SKIP() << "no " << kPython << ": XML parse checks skipped";
  const double max_line = 2.0 * (l.config.packing.radius + l.config.packing.half_width());
  EXPECT_EQ(run_checker(dir.path(), "particles " + particles.string() + " " + std::to_string(p.size())), "");
  EXPECT_EQ(run_checker(dir.path(), "contacts " + contacts.string() + " " + std::to_string(p.size() + images) + " " +
                                        std::to_string(lines) + " " + std::to_string(max_line)),
            "");
  EXPECT_EQ(run_checker(dir.path(), "pvd " + pvd.string() + " 2"), "");
  // and the checker does fail on a wrong count
  EXPECT_NE(run_checker(dir.path(), "particles " + particles.string() + " " + std::to_string(p.size() + 1)), "");
}

TEST(Vtk, RecorderWritesTheFramesOfAWaveRunAndAPvdOfThem) {
  Lattice l = lattice(8, 0.0);
  System& s = l.system;
  const double dt = l.config.wave.time_step;
  for (std::size_t q = 0; q < s.particles.size(); ++q)
    if (s.particles.layer[q] == 0) s.particles.velocity[q].z = 1e-3;
  TempDir dir("recorder");
  VtkOptions options;
  options.dir = dir.path() / "vtk";
  options.times = {0.0, 10 * dt, 10.2 * dt, 20 * dt};  // 10.2 dt rounds onto the frame at 10 dt
  options.contacts_time = 5 * dt;
  check_vtk_options(options, 20 * dt);
  const std::size_t contacts_before = s.contacts.size();
  VtkRecorder recorder(options, dt, l.volume_per_particle);
  recorder.at_step(s, 0);
  for (int step = 1; step <= 20; ++step) {
    velocity_verlet_step(s, dt);
    recorder.at_step(s, step);
  }
  EXPECT_EQ(s.contacts.size(), contacts_before) << "the caller's snapshot is left alone";
  EXPECT_EQ(recorder.frames_written(), 3u);
  ASSERT_EQ(recorder.frames().size(), 3u);
  EXPECT_DOUBLE_EQ(recorder.frames()[1].first, 10 * dt);
  EXPECT_EQ(recorder.frames()[2].second, "particles_0002.vtu");
  for (const char* f : {"particles_0000.vtu", "particles_0001.vtu", "particles_0002.vtu", "particles.pvd", "contacts.vtu"})
    EXPECT_TRUE(fs::exists(options.dir / f)) << f;
  EXPECT_EQ(test::read_vtk((options.dir / "contacts.vtu").string()).cells, static_cast<long>(touching(s.contacts)));
  EXPECT_FALSE(fs::exists(options.dir / "particles_0000.pvtu")) << "one process writes plain .vtu files";

  // A resumed run (a new recorder from step 15 on) lists the frames written before it.
  fs::remove(options.dir / "particles.pvd");
  VtkRecorder resumed(options, dt, l.volume_per_particle);
  resumed.at_step(s, 15);
  EXPECT_EQ(resumed.frames_written(), 0u);
  EXPECT_EQ(resumed.frames().size(), 2u);
  if (!have_python()) GTEST_SKIP() << "no " << kPython << ": XML parse checks skipped";
  EXPECT_EQ(run_checker(dir.path(), "pvd " + (options.dir / "particles.pvd").string() + " 2"), "");
  EXPECT_EQ(run_checker(dir.path(), "particles " + (options.dir / "particles_0001.vtu").string() + " " +
                                        std::to_string(s.particles.size())),
            "");
}

// Bit for bit: each Float64 array is the double in memory, and the ids number the particles.
TEST(Vtk, ABinaryFrameHoldsEveryParticlePositionBitForBitAndIdsZeroToNMinusOne) {
  Lattice l = lattice(6, 2.0);
  Particles& p = l.system.particles;
  for (std::size_t q = 0; q < p.size(); ++q) p.velocity[q] = {1e-3 * std::sin(q + 1.0), -1e-4 / (q + 1.0), std::exp(-1.0 * q)};
  const auto stress = particle_stress(p, l.system.contacts, l.volume_per_particle);
  TempDir dir("binary");
  const fs::path file = dir.path() / "particles_0000.vtu";
  write_particles_vtu(file, p, stress, 2.5e-5);
  const test::VtkFile f = test::read_vtk(file.string());
  EXPECT_EQ(f.root.at("byte_order"), "LittleEndian");
  EXPECT_EQ(f.root.at("header_type"), "UInt64");
  EXPECT_EQ(f.encoding, "raw");
  const std::size_t n = p.size();
  ASSERT_EQ(f.points, static_cast<long>(n));
  for (const auto& [key, a] : f.arrays)
    if (a.section != "FieldData") EXPECT_EQ(a.format, "appended") << key;
  const auto xyz = f.at("Points/Points").doubles();
  const auto v = f.at("PointData/velocity").doubles();
  const auto r = f.at("PointData/radius").doubles();
  const auto sigma = f.at("PointData/stress").doubles();
  const auto id = f.at("PointData/id").integers();
  const auto layer = f.at("PointData/layer").integers();
  const auto frozen = f.at("PointData/frozen").integers();
  ASSERT_EQ(xyz.size(), 3 * n);
  ASSERT_EQ(v.size(), 3 * n);
  ASSERT_EQ(r.size(), n);
  ASSERT_EQ(sigma.size(), 9 * n);
  ASSERT_EQ(id.size(), n);
  std::size_t differing = 0;
  auto same = [](double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; };
  for (std::size_t q = 0; q < n; ++q) {
    for (int c = 0; c < 3; ++c) differing += !same(xyz[3 * q + c], p.position[q][c]) + !same(v[3 * q + c], p.velocity[q][c]);
    for (int c = 0; c < 9; ++c) differing += !same(sigma[9 * q + c], stress[q][c]);
    differing += !same(r[q], p.radius[q]);
    differing += id[q] != static_cast<std::int64_t>(q);
    differing += layer[q] != p.layer[q];
    differing += frozen[q] != p.frozen[q];
  }
  EXPECT_EQ(differing, 0u);
  const auto conn = f.at("Cells/connectivity").integers(), offsets = f.at("Cells/offsets").integers();
  const auto types = f.at("Cells/types").integers();
  ASSERT_EQ(conn.size(), n);
  for (std::size_t q = 0; q < n; ++q) {
    EXPECT_EQ(conn[q], static_cast<std::int64_t>(q));
    EXPECT_EQ(offsets[q], static_cast<std::int64_t>(q + 1));
    EXPECT_EQ(types[q], 1);  // VTK_VERTEX
  }
  // id 8 + position 24 + radius 8 + velocity 24 + stress 72 + layer 4 + frozen 1 + cell 8 + 8 + 1
  // = 158 bytes a particle, and a header of a few kB
  const double per_particle = static_cast<double>(fs::file_size(file)) / static_cast<double>(n);
  EXPECT_LT(per_particle, 158.0 + 4000.0 / n) << "bytes per particle";
}

TEST(Vtk, APieceHoldsTheFirstCountParticlesUnderTheirGlobalIds) {
  Lattice l = lattice(6, 0.0);
  const Particles& p = l.system.particles;
  const std::size_t count = p.size() / 3;
  std::vector<std::uint32_t> ids(p.size());
  for (std::size_t q = 0; q < ids.size(); ++q) ids[q] = static_cast<std::uint32_t>(1000 + 7 * q);
  TempDir dir("piece");
  const fs::path file = dir.path() / "particles_0000_r1.vtu";
  const auto stress = particle_stress(p, l.system.contacts, l.volume_per_particle);
  write_particles_vtu(file, p, stress, 0.0, VtkPiece{count, ids});
  const test::VtkFile f = test::read_vtk(file.string());
  ASSERT_EQ(f.points, static_cast<long>(count));
  const auto id = f.at("PointData/id").integers();
  const auto xyz = f.at("Points/Points").doubles();
  ASSERT_EQ(id.size(), count);
  ASSERT_EQ(xyz.size(), 3 * count);
  for (std::size_t q = 0; q < count; ++q) {
    EXPECT_EQ(id[q], 1000 + 7 * static_cast<std::int64_t>(q));
    EXPECT_EQ(xyz[3 * q + 2], p.position[q].z);
  }
  // the ids must fit the particles
  std::vector<std::uint32_t> short_ids(3);
  EXPECT_THROW(write_particles_vtu(dir.path() / "bad.vtu", p, stress, 0.0, VtkPiece{count, short_ids}), Error);
  EXPECT_FALSE(fs::exists(dir.path() / "bad.vtu"));
}

TEST(Vtk, APvtuDeclaresTheArraysOfItsPiecesAndListsThem) {
  Lattice l = lattice(6, 2.0);
  const Particles& p = l.system.particles;
  TempDir dir("pvtu");
  const auto stress = particle_stress(p, l.system.contacts, l.volume_per_particle);
  write_particles_vtu(dir.path() / "particles_0000_r0.vtu", p, stress, 0.0);
  write_particles_pvtu(dir.path() / "particles_0000.pvtu", {"particles_0000_r0.vtu", "particles_0000_r1.vtu"}, true);
  write_contacts_vtu(dir.path() / "contacts_r0.vtu", p, l.system.contacts, l.system.box, 0.0);
  write_contacts_pvtu(dir.path() / "contacts.pvtu", {"contacts_r0.vtu"});
  for (const auto& [pvtu, piece] : {std::pair{"particles_0000.pvtu", "particles_0000_r0.vtu"}, std::pair{"contacts.pvtu", "contacts_r0.vtu"}}) {
    const test::VtkFile list = test::read_vtk((dir.path() / pvtu).string());
    const test::VtkFile one = test::read_vtk((dir.path() / piece).string());
    EXPECT_EQ(list.root.at("type"), "PUnstructuredGrid") << pvtu;
    EXPECT_EQ(list.sources.front(), piece) << pvtu;
    std::map<std::string, std::pair<std::string, int>> declared, held;
    for (const auto& [key, a] : list.declared) declared[key.substr(1)] = {a.type, a.components};  // PPointData -> PointData
    for (const auto& [key, a] : one.arrays)
      if (a.section == "PointData" || a.section == "CellData" || a.section == "Points") held[key] = {a.type, a.components};
    EXPECT_EQ(declared, held) << pvtu << ": its PDataArrays are not the arrays of its pieces";
  }
  EXPECT_EQ(test::read_vtk((dir.path() / "particles_0000.pvtu").string()).sources.size(), 2u);
  EXPECT_NE(read_file(dir.path() / "particles_0000.pvtu").find("<PPointData Scalars=\"radius\" Vectors=\"velocity\" Tensors=\"stress\">"),
            std::string::npos)
      << "the active arrays of the pieces";
  EXPECT_NE(read_file(dir.path() / "particles_0000.pvtu").find("<!-- written by granwave"), std::string::npos)
      << "the .pvtu carries granwave's comment (study/output_folder.hpp recognises its own files by it)";
}
