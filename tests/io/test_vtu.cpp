// write_vtu / PvdSeries: the files are parsed back and checked for what ParaView relies on:
// point and cell counts equal to the owned particles, one array per field with the right
// component count, type and values, halo copies absent, series entries in time order.
#include "scratch_dir.hpp"

#include <sphmix/io/vtu.hpp>
#include <sphmix/physics/fields.hpp>

#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdlib>
#include <map>
#include <sstream>
#include <string>
#include <vector>

using namespace sphmix;
using sphmix_test::read_file;
using sphmix_test::ScratchDir;

namespace {

/// One <DataArray> element read back: attributes and whitespace-separated values.
struct Array {
  std::map<std::string, std::string> attr;
  std::vector<std::string> tokens;
  [[nodiscard]] int components() const {
    const auto it = attr.find("NumberOfComponents");
    return it == attr.end() ? 1 : std::stoi(it->second);
  }
  [[nodiscard]] double value(std::size_t k) const { return std::strtod(tokens.at(k).c_str(), nullptr); }
};

/// Attributes of the tag starting at `text` (up to its closing '>').
std::map<std::string, std::string> attributes(const std::string& tag) {
  std::map<std::string, std::string> out;
  std::size_t pos = 0;
  while (true) {
    const std::size_t eq = tag.find("=\"", pos);
    if (eq == std::string::npos) break;
    std::size_t key_start = tag.rfind(' ', eq);
    key_start = key_start == std::string::npos ? 0 : key_start + 1;
    const std::size_t end = tag.find('"', eq + 2);
    out[tag.substr(key_start, eq - key_start)] = tag.substr(eq + 2, end - eq - 2);
    pos = end + 1;
  }
  return out;
}

/// The text between <name ...> and </name> (the first such element).
std::string section(const std::string& doc, const std::string& name) {
  const std::size_t open = doc.find("<" + name + ">");
  const std::size_t close = doc.find("</" + name + ">");
  REQUIRE(open != std::string::npos);
  REQUIRE(close != std::string::npos);
  return doc.substr(open, close - open);
}

/// Every DataArray in `text`, by Name.
std::map<std::string, Array> arrays(const std::string& text) {
  std::map<std::string, Array> out;
  std::size_t pos = 0;
  while ((pos = text.find("<DataArray", pos)) != std::string::npos) {
    const std::size_t tag_end = text.find('>', pos);
    const std::size_t close = text.find("</DataArray>", tag_end);
    Array a;
    a.attr = attributes(text.substr(pos, tag_end - pos));
    std::istringstream values(text.substr(tag_end + 1, close - tag_end - 1));
    for (std::string t; values >> t;) a.tokens.push_back(t);
    out[a.attr["Name"]] = a;
    pos = close;
  }
  return out;
}

std::size_t count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t pos = s.find(what); pos != std::string::npos; pos = s.find(what, pos + 1)) ++n;
  return n;
}

/// A 2-D soil set with distinguishable values: 5 owned particles and 2 halo copies.
SoilSet<2> make_soil() {
  SoilSet<2> s;
  for (global_id_t id = 0; id < 5; ++id) {
    const double x = double(id);
    const index_t i = s.add(100 + id, Vec<2, double>(0.5 * x, -0.25 * x));
    s.get<field::Velocity>(i) = Vec<2, double>(1.0 + x, 1.0 / 3.0);
    s.get<field::Mass>(i) = 2.0 + x;
    s.get<field::Density>(i) = 1800.0 + 0.1 * x;
    s.get<field::Porosity>(i) = 0.4;
    Mat3<double> sigma;
    sigma << -1e4 * x, 11, 12, 21, 22, 23, 31, 32, -2e4 - x;
    s.get<field::EffectiveStress>(i) = sigma;
  }
  s.add_halo(900, Vec<2, double>(99.0, 99.0));
  s.add_halo_copy(0, Vec<2, double>(-99.0, -99.0));  // same global id as particle 0
  return s;
}

// A user field with a 2 × 2 tensor, to check the 3 × 3 padding.
struct Strain : field::TensorField<Strain> {
  static constexpr const char* label = "strain";
};
struct Phase {
  template <int, class>
  using type = std::int32_t;
  static constexpr const char* label = "phase";
};

}  // namespace

TEST_CASE("vtu: counts, components, values; halo copies left out", "[io][vtu]") {
  ScratchDir dir("vtu");
  const SoilSet<2> soil = make_soil();
  REQUIRE(soil.owned_size() == 5);
  REQUIRE(soil.size() == 7);

  std::vector<double> excess(soil.owned_size());
  for (index_t i = 0; i < soil.owned_size(); ++i) excess[i] = -0.5 * double(i);
  std::vector<double> with_halo(soil.size(), 7.0);
  const PointScalars extra{{"excess_pore_pressure", excess}, {"with_halo", with_halo}};

  const auto path = dir / "out/soil_0000.vtu";
  write_vtu(path, soil, extra);
  CHECK(dir.files() == std::vector<std::string>{"out/soil_0000.vtu"});  // no temporary left
  const std::string doc = read_file(path);
  CHECK(doc == format_vtu(soil, extra));

  CHECK(doc.rfind("<?xml", 0) == 0);
  CHECK(doc.find("<VTKFile type=\"UnstructuredGrid\"") != std::string::npos);
  CHECK(count(doc, "<DataArray") == count(doc, "</DataArray>"));
  const auto piece = attributes(doc.substr(doc.find("<Piece"), doc.find('>', doc.find("<Piece")) - doc.find("<Piece")));
  CHECK(piece.at("NumberOfPoints") == "5");
  CHECK(piece.at("NumberOfCells") == "5");

  const auto pd = arrays(section(doc, "PointData"));
  struct Expect {
    const char* name;
    const char* type;
    int components;
  };
  const Expect expected[] = {{"global_id", "UInt64", 1},         {"position", "Float64", 3},
                             {"velocity", "Float64", 3},         {"mass", "Float64", 1},
                             {"density", "Float64", 1},          {"porosity", "Float64", 1},
                             {"effective_stress", "Float64", 9}, {"excess_pore_pressure", "Float64", 1},
                             {"with_halo", "Float64", 1}};
  CHECK(pd.size() == std::size(expected));
  for (const Expect& e : expected) {
    INFO(e.name);
    REQUIRE(pd.count(e.name) == 1);
    const Array& a = pd.at(e.name);
    CHECK(a.attr.at("type") == e.type);
    CHECK(a.components() == e.components);
    CHECK(a.tokens.size() == 5u * std::size_t(e.components));  // owned particles only
  }

  for (index_t i = 0; i < 5; ++i) {
    const double x = double(i);
    CHECK(pd.at("global_id").tokens[i] == std::to_string(100 + i));
    CHECK(pd.at("position").value(3 * i + 0) == 0.5 * x);
    CHECK(pd.at("position").value(3 * i + 1) == -0.25 * x);
    CHECK(pd.at("position").value(3 * i + 2) == 0.0);
    CHECK(pd.at("velocity").value(3 * i + 1) == 1.0 / 3.0);  // exact round trip
    CHECK(pd.at("mass").value(i) == 2.0 + x);
    CHECK(pd.at("density").value(i) == 1800.0 + 0.1 * x);
    CHECK(pd.at("effective_stress").value(9 * i + 0) == -1e4 * x);
    CHECK(pd.at("effective_stress").value(9 * i + 1) == 11.0);  // row-major: xy after xx
    CHECK(pd.at("effective_stress").value(9 * i + 3) == 21.0);
    CHECK(pd.at("effective_stress").value(9 * i + 8) == -2e4 - x);
    CHECK(pd.at("excess_pore_pressure").value(i) == -0.5 * x);
  }
  // Neither halo copy appears: not the one with its own id, not the copy of particle 0.
  const auto& ids = pd.at("global_id").tokens;
  CHECK(std::find(ids.begin(), ids.end(), "900") == ids.end());
  CHECK(std::count(ids.begin(), ids.end(), "100") == 1);
  CHECK(doc.find("99") == std::string::npos);

  const auto points = arrays(section(doc, "Points"));
  REQUIRE(points.size() == 1);
  const Array& p = points.begin()->second;
  CHECK(p.components() == 3);
  CHECK(p.tokens == pd.at("position").tokens);

  const auto cells = arrays(section(doc, "Cells"));
  CHECK(cells.at("connectivity").tokens == std::vector<std::string>{"0", "1", "2", "3", "4"});
  CHECK(cells.at("offsets").tokens == std::vector<std::string>{"1", "2", "3", "4", "5"});
  CHECK(cells.at("types").tokens == std::vector<std::string>(5, "1"));  // VTK_VERTEX
}

TEST_CASE("vtu: 2x2 tensors pad to 3x3, 3-D vectors, float and int32 types", "[io][vtu]") {
  using Set = ParticleSet<3, float, field::Position, field::Mass, Strain, Phase>;
  Set s;
  const index_t i = s.add(7, Vec<3, float>(1.5f, 2.5f, 3.5f));
  s.get<field::Mass>(i) = 0.1f;
  s.get<Strain>(i) << 1, 2, 3, 4, 5, 6, 7, 8, 9;
  s.get<Phase>(i) = -3;
  const auto pd = arrays(section(format_vtu(s), "PointData"));
  CHECK(pd.at("position").tokens == std::vector<std::string>{"1.5", "2.5", "3.5"});
  CHECK(pd.at("mass").attr.at("type") == "Float32");
  CHECK(pd.at("mass").tokens == std::vector<std::string>{"0.1"});  // shortest float text
  CHECK(pd.at("strain").components() == 9);
  CHECK(pd.at("phase").attr.at("type") == "Int32");
  CHECK(pd.at("phase").tokens == std::vector<std::string>{"-3"});

  using Set2 = ParticleSet<2, double, field::Position, Strain>;
  Set2 t;
  t.add(1, Vec<2, double>(1, 2));
  t.get<Strain>(0) << 1, 2, 3, 4;
  const auto pd2 = arrays(section(format_vtu(t), "PointData"));
  CHECK(pd2.at("strain").components() == 9);
  CHECK(pd2.at("strain").tokens == std::vector<std::string>{"1", "2", "0", "3", "4", "0", "0", "0", "0"});
}

namespace {
/// A particle container that is not a ParticleSet and has no owned/halo split.
struct MiniSet {
  std::vector<global_id_t> id{4, 5};
  std::vector<Vec<2, double>> x{Vec<2, double>(1, 1), Vec<2, double>(2, 2)};
  [[nodiscard]] std::size_t size() const { return x.size(); }
  template <class Tag>
  [[nodiscard]] const std::vector<Vec<2, double>>& get() const {
    return x;
  }
  template <class F>
  void for_each_field(F&& f) const {
    f(field::GlobalId{}, id);
    f(field::Position{}, x);
  }
};
static_assert(VtuWritable<MiniSet>);
static_assert(VtuWritable<SoilSet<3>>);
static_assert(!VtuWritable<std::vector<double>>);
}  // namespace

TEST_CASE("vtu: any container with the interface; size() when there is no owned_size()", "[io][vtu]") {
  const std::string doc = format_vtu(MiniSet{});
  CHECK(doc.find("NumberOfPoints=\"2\"") != std::string::npos);
  CHECK(arrays(section(doc, "PointData")).at("global_id").tokens == std::vector<std::string>{"4", "5"});
}

TEST_CASE("vtu: bad extra arrays are refused before any file is made", "[io][vtu]") {
  ScratchDir dir("vtu_bad");
  const SoilSet<2> soil = make_soil();
  CHECK_THROWS_AS(write_vtu(dir / "a.vtu", soil, {{"short", std::vector<double>(3)}}), std::invalid_argument);
  CHECK_THROWS_AS(write_vtu(dir / "b.vtu", soil, {{"mass", std::vector<double>(5)}}), std::invalid_argument);
  CHECK_THROWS_AS(write_vtu(dir / "c.vtu", soil, {{"", std::vector<double>(5)}}), std::invalid_argument);
  CHECK(dir.files().empty());
}

TEST_CASE("vtu: names are XML-escaped", "[io][vtu]") {
  const SoilSet<2> soil = make_soil();
  const std::string doc = format_vtu(soil, {{"p<\"x\">&", std::vector<double>(5, 1.0)}});
  CHECK(doc.find("Name=\"p&lt;&quot;x&quot;&gt;&amp;\"") != std::string::npos);
}

namespace {
struct PvdEntry {
  double time;
  std::string part;
  std::string name;
  std::string file;
};
std::vector<PvdEntry> parse_pvd(const std::string& doc) {
  std::vector<PvdEntry> out;
  for (std::size_t pos = doc.find("<DataSet"); pos != std::string::npos; pos = doc.find("<DataSet", pos + 1)) {
    auto a = attributes(doc.substr(pos, doc.find("/>", pos) - pos));
    out.push_back({std::strtod(a["timestep"].c_str(), nullptr), a["part"], a["name"], a["file"]});
  }
  return out;
}
}  // namespace

TEST_CASE("pvd: rewritten after each add, entries in time order", "[io][pvd]") {
  ScratchDir dir("pvd");
  const auto pvd_path = dir / "run/series.pvd";
  PvdSeries pvd(pvd_path);

  pvd.add(0.2, "soil_2.vtu", "soil");
  // Readable after the first add already.
  auto entries = parse_pvd(read_file(pvd_path));
  REQUIRE(entries.size() == 1);
  CHECK(entries[0].file == "soil_2.vtu");

  pvd.add(0.0, "soil_0.vtu", "soil");
  pvd.add(0.0, dir.path() / "run/water_0.vtu", "water");  // absolute: stored relative
  pvd.add(0.2, "water_2.vtu", "water");
  pvd.add(0.1, "water_1.vtu", "water");
  pvd.add(0.1, "soil_1.vtu", "soil");
  pvd.add(0.1, "soil_1b.vtu", "soil");  // same time and part: replaces

  const std::string doc = read_file(pvd_path);
  CHECK(doc == pvd.str());
  CHECK(doc.find("<VTKFile type=\"Collection\"") != std::string::npos);
  entries = parse_pvd(doc);
  REQUIRE(entries.size() == 6);
  for (std::size_t k = 1; k < entries.size(); ++k) CHECK(entries[k - 1].time <= entries[k].time);
  const std::vector<std::string> files{"soil_0.vtu",  "water_0.vtu", "soil_1b.vtu",
                                       "water_1.vtu", "soil_2.vtu",  "water_2.vtu"};
  for (std::size_t k = 0; k < entries.size(); ++k) {
    INFO(k);
    CHECK(entries[k].file == files[k]);
    CHECK(entries[k].name == (k % 2 == 0 ? "soil" : "water"));
    CHECK(entries[k].part == (k % 2 == 0 ? "0" : "1"));  // integer part index per dataset
  }
  CHECK(dir.files() == std::vector<std::string>{"run/series.pvd"});
  CHECK_THROWS_AS(pvd.add(0.3, ""), std::invalid_argument);
}
