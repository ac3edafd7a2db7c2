#include "io/snapshot_files.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace gyrocomp::snapshot_files {
namespace {

// Segments of a drawn circle.
constexpr int kCircleSegments = 48;

struct Point {
  double x = 0, y = 0, z = 0;
};
Point operator+(Point a, Point b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
Point operator*(Point a, double s) { return {a.x * s, a.y * s, a.z * s}; }
Point Cross(Point a, Point b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
Point Unit(Point a) {
  const double n = std::sqrt(a.x * a.x + a.y * a.y + a.z * a.z);
  return n > 0 ? a * (1.0 / n) : Point{0, 0, 1};
}
Point FromProto(const v1::Vec3& v) { return {v.x(), v.y(), v.z()}; }

// Two unit vectors normal to `axis` and to each other.
void Basis(Point axis, Point* u, Point* v) {
  const Point other = std::abs(axis.x) < 0.9 ? Point{1, 0, 0} : Point{0, 1, 0};
  *u = Unit(Cross(axis, other));
  *v = Cross(axis, *u);
}

std::string Number(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.9g", v);
  return text;
}

template <typename Values>
void AppendValues(std::string& out, const Values& values) {
  int column = 0;
  for (const auto& v : values) {
    out += Number(static_cast<double>(v));
    out += ++column % 12 == 0 ? '\n' : ' ';
  }
  out += '\n';
}

void DataArray(std::string& out, const char* type, const char* name, int components,
               const std::string& values) {
  out += "        <DataArray type=\"";
  out += type;
  out += "\"";
  if (name) out += std::string(" Name=\"") + name + "\"";
  if (components > 1) out += " NumberOfComponents=\"" + std::to_string(components) + "\"";
  out += " format=\"ascii\">\n";
  out += values;
  out += "        </DataArray>\n";
}

template <typename Values>
void DataArray(std::string& out, const char* type, const char* name, int components,
               const Values& values) {
  std::string text;
  AppendValues(text, values);
  DataArray(out, type, name, components, text);
}

std::string Header(const v1::Snapshot& s, double time) {
  std::string out = "<?xml version=\"1.0\"?>\n<!-- gyrocomp snapshot " + std::to_string(s.index()) +
                    ", stage " + s.stage() + ", t = " + Number(s.time()) + " s, engine clock " +
                    Number(s.engine_time()) + " s, step " + std::to_string(s.step()) + " -->\n";
  out += "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n";
  out += "  <PolyData>\n    <FieldData>\n";
  out += "      <DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"ascii\">" +
         Number(time) + "</DataArray>\n";
  out += "    </FieldData>\n";
  return out;
}

std::string Footer() { return "    </Piece>\n  </PolyData>\n</VTKFile>\n"; }

std::string PieceTag(std::size_t points, std::size_t verts, std::size_t lines, std::size_t polys) {
  return "    <Piece NumberOfPoints=\"" + std::to_string(points) + "\" NumberOfVerts=\"" +
         std::to_string(verts) + "\" NumberOfLines=\"" + std::to_string(lines) +
         "\" NumberOfStrips=\"0\" NumberOfPolys=\"" + std::to_string(polys) + "\">\n";
}

// Cells as connectivity + offsets.
void Cells(std::string& out, const char* tag, const std::vector<std::int64_t>& connectivity,
           const std::vector<std::int64_t>& offsets) {
  out += std::string("      <") + tag + ">\n";
  DataArray(out, "Int64", "connectivity", 1, connectivity);
  DataArray(out, "Int64", "offsets", 1, offsets);
  out += std::string("      </") + tag + ">\n";
}

void Points(std::string& out, const char* type, const std::string& values) {
  out += "      <Points>\n";
  DataArray(out, type, nullptr, 3, values);
  out += "      </Points>\n";
}

std::size_t Count(const v1::Snapshot& s) { return static_cast<std::size_t>(s.ids_size()); }

void WriteWhole(const std::string& path, const std::string& text) {
  std::error_code made;
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  if (!parent.empty()) std::filesystem::create_directories(parent, made);
  if (made) throw std::runtime_error("cannot make the folder '" + parent.string() + "': " + made.message());
  const std::string temporary = path + ".tmp";
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    out << text;
    out.close();
    if (!out) throw std::runtime_error("cannot write '" + temporary + "'");
  }
  std::error_code ec;
  std::filesystem::rename(temporary, path, ec);
  if (ec) {
    std::filesystem::remove(temporary, ec);
    throw std::runtime_error("cannot write '" + path + "': " + ec.message());
  }
}

// The box a LAMMPS frame states: the particles and the mold.
void Bounds(const v1::Snapshot& s, double lo[3], double hi[3]) {
  for (int a = 0; a < 3; ++a) {
    lo[a] = std::numeric_limits<double>::infinity();
    hi[a] = -lo[a];
  }
  for (std::size_t k = 0; k < Count(s); ++k) {
    const double r = s.radii(static_cast<int>(k));
    for (int a = 0; a < 3; ++a) {
      const double x = s.positions(static_cast<int>(3 * k) + a);
      lo[a] = std::min(lo[a], x - r);
      hi[a] = std::max(hi[a], x + r);
    }
  }
  for (const v1::SnapshotCylinder& c : s.cylinders()) {
    const Point centre = FromProto(c.center()), axis = Unit(FromProto(c.axis()));
    for (double along : {c.bottom(), c.top()}) {
      const Point p = centre + axis * along;
      const double q[3] = {p.x, p.y, p.z};
      for (int a = 0; a < 3; ++a) {
        lo[a] = std::min(lo[a], q[a] - c.radius());
        hi[a] = std::max(hi[a], q[a] + c.radius());
      }
    }
  }
  for (int a = 0; a < 3; ++a) {
    if (!(hi[a] > lo[a])) lo[a] = -1.0, hi[a] = 1.0;
  }
}

std::string BoxLines(const v1::Snapshot& s) {
  double lo[3], hi[3];
  Bounds(s, lo, hi);
  std::string out = "ITEM: BOX BOUNDS ff ff ff\n";
  for (int a = 0; a < 3; ++a) out += Number(lo[a]) + " " + Number(hi[a]) + "\n";
  return out;
}

}  // namespace

std::string VtkParticles(const v1::Snapshot& s, double time) {
  const std::size_t n = Count(s);
  std::string out = Header(s, time);
  out += PieceTag(n, n, 0, 0);
  out += "      <PointData Scalars=\"radius\" Vectors=\"velocity\">\n";
  DataArray(out, "Int64", "id", 1, s.ids());
  DataArray(out, "Float32", "radius", 1, s.radii());
  std::vector<float> diameter(s.radii().begin(), s.radii().end());
  for (float& d : diameter) d *= 2.0f;
  DataArray(out, "Float32", "diameter", 1, diameter);
  DataArray(out, "Float32", "velocity", 3, s.velocities());
  DataArray(out, "Float32", "angular_velocity", 3, s.angular_velocities());
  DataArray(out, "Float32", "force", 3, s.forces());
  DataArray(out, "Int32", "coordination", 1, s.coordination());
  // The sum of each particle's contact normal forces: what colours a force picture.
  std::vector<float> normal(n, 0.0f);
  for (int c = 0; c < s.contact_first_size(); ++c) {
    normal[s.contact_first(c)] += s.contact_normal_forces(c);
    normal[s.contact_second(c)] += s.contact_normal_forces(c);
  }
  DataArray(out, "Float32", "contact_normal_force_sum", 1, normal);
  out += "      </PointData>\n";
  std::string points;
  AppendValues(points, s.positions());
  Points(out, "Float32", points);
  std::vector<std::int64_t> connectivity(n), offsets(n);
  for (std::size_t k = 0; k < n; ++k) {
    connectivity[k] = static_cast<std::int64_t>(k);
    offsets[k] = static_cast<std::int64_t>(k + 1);
  }
  Cells(out, "Verts", connectivity, offsets);
  out += Footer();
  return out;
}

std::string VtkContacts(const v1::Snapshot& s, double time) {
  const std::size_t n = Count(s);
  const std::size_t m = static_cast<std::size_t>(s.contact_first_size());
  std::string out = Header(s, time);
  out += PieceTag(n, 0, m, 0);
  out += "      <CellData Scalars=\"normal_force\">\n";
  DataArray(out, "Float32", "normal_force", 1, s.contact_normal_forces());
  out += "      </CellData>\n";
  std::string points;
  AppendValues(points, s.positions());
  Points(out, "Float32", points);
  std::vector<std::int64_t> connectivity, offsets;
  for (std::size_t c = 0; c < m; ++c) {
    connectivity.push_back(s.contact_first(static_cast<int>(c)));
    connectivity.push_back(s.contact_second(static_cast<int>(c)));
    offsets.push_back(static_cast<std::int64_t>(2 * (c + 1)));
  }
  Cells(out, "Lines", connectivity, offsets);
  out += Footer();
  return out;
}

std::string VtkWalls(const v1::Snapshot& s, double time) {
  std::vector<double> points;
  std::vector<std::int64_t> connectivity, offsets;
  std::vector<int> wall;
  auto add_point = [&](Point p) {
    points.insert(points.end(), {p.x, p.y, p.z});
    return static_cast<std::int64_t>(points.size() / 3 - 1);
  };
  auto close_cell = [&](int w) {
    offsets.push_back(static_cast<std::int64_t>(connectivity.size()));
    wall.push_back(w);
  };
  int w = 0;
  for (const v1::SnapshotPlane& plane : s.planes()) {
    Point u, v;
    const Point normal = Unit(FromProto(plane.normal()));
    Basis(normal, &u, &v);
    const Point centre = FromProto(plane.point());
    for (int k = 0; k < kCircleSegments; ++k) {
      const double a = 2.0 * std::numbers::pi * k / kCircleSegments;
      connectivity.push_back(
          add_point(centre + (u * std::cos(a) + v * std::sin(a)) * plane.radius()));
    }
    close_cell(w++);
  }
  for (const v1::SnapshotCylinder& c : s.cylinders()) {
    Point u, v;
    const Point axis = Unit(FromProto(c.axis()));
    Basis(axis, &u, &v);
    const Point centre = FromProto(c.center());
    std::vector<std::int64_t> bottom, top;
    for (int k = 0; k < kCircleSegments; ++k) {
      const double a = 2.0 * std::numbers::pi * k / kCircleSegments;
      const Point rim = (u * std::cos(a) + v * std::sin(a)) * c.radius();
      bottom.push_back(add_point(centre + axis * c.bottom() + rim));
      top.push_back(add_point(centre + axis * c.top() + rim));
    }
    for (int k = 0; k < kCircleSegments; ++k) {
      const int next = (k + 1) % kCircleSegments;
      connectivity.insert(connectivity.end(), {bottom[k], bottom[next], top[next], top[k]});
      close_cell(w);
    }
    ++w;
  }
  std::string out = Header(s, time);
  out += "    <!-- walls, by the cell array wall:";
  int k = 0;
  for (const v1::SnapshotPlane& plane : s.planes()) out += " " + std::to_string(k++) + " " + plane.name();
  for (const v1::SnapshotCylinder& c : s.cylinders()) out += " " + std::to_string(k++) + " " + c.name();
  out += " -->\n";
  out += PieceTag(points.size() / 3, 0, 0, offsets.size());
  out += "      <CellData Scalars=\"wall\">\n";
  DataArray(out, "Int32", "wall", 1, wall);
  out += "      </CellData>\n";
  std::string text;
  AppendValues(text, points);
  Points(out, "Float64", text);
  Cells(out, "Polys", connectivity, offsets);
  out += Footer();
  return out;
}

std::string LammpsAtoms(const v1::Snapshot& s) {
  const std::size_t n = Count(s);
  std::string out = "ITEM: TIMESTEP\n" + std::to_string(s.step()) + "\nITEM: TIME\n" +
                    Number(s.time()) + "\nITEM: NUMBER OF ATOMS\n" + std::to_string(n) + "\n";
  out += BoxLines(s);
  // LAMMPS ids start at 1: id = the particle's id + 1.
  out += "ITEM: ATOMS id type radius x y z vx vy vz omegax omegay omegaz fx fy fz coordination\n";
  for (std::size_t k = 0; k < n; ++k) {
    const int i = static_cast<int>(k);
    out += std::to_string(s.ids(i) + 1) + " 1 " + Number(s.radii(i));
    for (const auto* values : {&s.positions(), &s.velocities(), &s.angular_velocities(), &s.forces()}) {
      for (int a = 0; a < 3; ++a) out += " " + Number(values->Get(3 * i + a));
    }
    out += " " + std::to_string(s.coordination(i)) + "\n";
  }
  return out;
}

std::string LammpsContacts(const v1::Snapshot& s) {
  const int m = s.contact_first_size();
  std::string out = "ITEM: TIMESTEP\n" + std::to_string(s.step()) + "\nITEM: NUMBER OF ENTRIES\n" +
                    std::to_string(m) + "\n";
  out += BoxLines(s);
  out += "ITEM: ENTRIES index id1 id2 normal_force\n";
  for (int c = 0; c < m; ++c) {
    out += std::to_string(c + 1) + " " + std::to_string(s.ids(static_cast<int>(s.contact_first(c))) + 1) +
           " " + std::to_string(s.ids(static_cast<int>(s.contact_second(c))) + 1) + " " +
           Number(s.contact_normal_forces(c)) + "\n";
  }
  return out;
}

std::string SiblingPath(const std::string& path, const std::string& suffix) {
  const std::filesystem::path p(path);
  return (p.parent_path() / (p.stem().string() + suffix + p.extension().string())).string();
}

std::vector<double> SeriesTimes(const std::vector<v1::Snapshot>& snapshots) {
  double shift = 0.0;
  for (const v1::Snapshot& s : snapshots) {
    if (s.stage() == "load_and_gyrate") {
      shift = s.engine_time() - s.time();
      break;
    }
  }
  std::vector<double> times;
  for (const v1::Snapshot& s : snapshots) {
    const bool before_loading = s.stage() == "fill" || s.stage() == "settle" || s.stage() == "tilt";
    times.push_back(before_loading ? s.engine_time() - shift : s.time());
    // The end of the tilt is t = 0 exactly (the clock's sum may differ in the last bit).
    if (s.stage() == "tilt" && shift != 0.0 && std::abs(times.back()) < 1e-12) times.back() = 0.0;
  }
  return times;
}

std::vector<std::string> WriteVtk(const v1::Snapshot& s, const std::string& path) {
  const double time = SeriesTimes({s}).front();
  const std::vector<std::string> paths = {path, SiblingPath(path, "_contacts"),
                                          SiblingPath(path, "_walls")};
  WriteWhole(paths[0], VtkParticles(s, time));
  WriteWhole(paths[1], VtkContacts(s, time));
  WriteWhole(paths[2], VtkWalls(s, time));
  return paths;
}

std::vector<std::string> WriteVtkSeries(const std::vector<v1::Snapshot>& snapshots,
                                        const std::string& pvd_path) {
  const std::filesystem::path pvd(pvd_path);
  const std::vector<double> times = SeriesTimes(snapshots);
  std::vector<std::string> written;
  std::string out =
      "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"1.0\" "
      "byte_order=\"LittleEndian\">\n  <Collection>\n";
  for (std::size_t k = 0; k < snapshots.size(); ++k) {
    char index[16];
    std::snprintf(index, sizeof index, "_%04d", snapshots[k].index());
    const std::string name = pvd.stem().string() + index + ".vtp";
    const std::filesystem::path file = pvd.parent_path() / name;
    const double time = times[k];
    WriteWhole(file.string(), VtkParticles(snapshots[k], time));
    WriteWhole(SiblingPath(file.string(), "_contacts"), VtkContacts(snapshots[k], time));
    WriteWhole(SiblingPath(file.string(), "_walls"), VtkWalls(snapshots[k], time));
    written.insert(written.end(), {file.string(), SiblingPath(file.string(), "_contacts"),
                                   SiblingPath(file.string(), "_walls")});
    // The end of the tilt is the state at t = 0 (loading starts from it, no
    // step between): with both, the series lists it once, as t = 0.
    const bool repeated = std::any_of(times.begin(), times.end(), [&](double other) {
      return &other != &times[k] && other == time && snapshots[k].stage() == "tilt";
    });
    if (repeated) {
      out += "    <!-- " + name + " (end of the tilt) is the state at t = 0 -->\n";
      continue;
    }
    int part = 0;
    for (const std::string& f : {name, SiblingPath(name, "_contacts"), SiblingPath(name, "_walls")}) {
      out += "    <DataSet timestep=\"" + Number(time) + "\" part=\"" + std::to_string(part++) +
             "\" file=\"" + f + "\"/>\n";
    }
  }
  out += "  </Collection>\n</VTKFile>\n";
  WriteWhole(pvd_path, out);
  written.insert(written.begin(), pvd_path);
  return written;
}

std::vector<std::string> WriteLammps(const std::vector<v1::Snapshot>& snapshots,
                                     const std::string& path) {
  std::string atoms, contacts;
  for (const v1::Snapshot& s : snapshots) {
    atoms += LammpsAtoms(s);
    contacts += LammpsContacts(s);
  }
  const std::string contacts_path = SiblingPath(path, "_contacts");
  WriteWhole(path, atoms);
  WriteWhole(contacts_path, contacts);
  return {path, contacts_path};
}

}  // namespace gyrocomp::snapshot_files
