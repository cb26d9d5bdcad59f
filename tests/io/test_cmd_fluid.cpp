// `pdm fluid` run as a user would: every scene or option error exits 1 with
// one line naming the field, option or particle; a short run writes
// energy.csv (exact header, one row per step from step 0), final.txt (one row
// per particle in the initial order), VTK frames that parse as XML with the
// sizes ParaView needs and agree with final.txt, a .pvd listing them, and PNG
// frames; results do not depend on the thread count; every shipped scene runs.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <numeric>
#include <sstream>
#include <string>
#include <vector>

#include "support/tool_run.hpp"
#include "support/vtk_read.hpp"

namespace {

namespace fs = std::filesystem;
using pdm_test::slurp;

using Rows = std::vector<std::vector<double>>;

/// Whitespace- or comma-separated numbers, one row per line (no header).
Rows read_rows(const std::string& text, char separator = ' ') {
  Rows rows;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (separator != ' ') std::replace(line.begin(), line.end(), separator, ' ');
    std::istringstream ls(line);
    std::vector<double> row;
    for (std::string tok; ls >> tok;) row.push_back(tok == "nan" ? NAN : std::stod(tok));
    if (!row.empty()) rows.push_back(row);
  }
  return rows;
}

/// The rows of an energy.csv after its header.
Rows energy_rows(const fs::path& path) {
  const std::string text = slurp(path);
  return read_rows(text.substr(std::min(text.size(), text.find('\n') + 1)), ',');
}

class FluidTool : public pdm_test::ToolTest {
 protected:
  /// A small 2D box scene; `extra` adds fields (",\"viscosity\": 1").
  std::string box_scene(const std::string& extra = "") const {
    return write("scene.json", R"J({"dim": 2, "domain": "box:0,1,0,1", "n": 40, "dt": 0.01, "steps": 3,
      "velocity": ["sin(pi*x)*cos(pi*y)", "-cos(pi*x)*sin(pi*y)"], "temperature": "y")J" +
                                   extra + "}");
  }
  /// Runs `fluid SCENE ARGS` expecting exit 1 and one line containing `message`.
  void expect_error(const std::string& args, const std::string& message) const {
    const auto r = run("fluid " + args);
    EXPECT_EQ(r.status, 1) << args << "\n" << r.err;
    EXPECT_NE(r.err.find(message), std::string::npos) << args << "\nexpected: " << message << "\ngot: " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "not one line: " << r.err;
  }
  /// A scene with the JSON object text `body` written to bad.json.
  void expect_scene_error(const std::string& body, const std::string& message) const {
    write("bad.json", body);
    expect_error("bad.json --out out", message);
  }
};

const std::string base = R"J("dim": 2, "domain": "box:0,1,0,1", "dt": 0.01, "steps": 1)J";

TEST_F(FluidTool, SceneErrorsNameTheField) {
  expect_scene_error("{" + base + R"J(, "n": 10, "viscosty": 0})J", "bad.json: unknown field 'viscosty'");
  expect_scene_error("{" + base + R"J(, "n": 10, "velocity": ["sin(", "0"]})J",
                     "bad.json: field 'velocity' axis 0: bad expression 'sin('");
  expect_scene_error("{" + base + R"J(, "n": 10, "density": "2*w"})J", "bad.json: field 'density': bad expression '2*w'");
  expect_scene_error("{" + base + R"J(, "n": 0})J", "bad.json: field 'n' = 0: the number of particles must be at least 1");
  expect_scene_error("{" + base + R"J(, "n": -3})J", "field 'n' = -3");
  expect_scene_error(R"J({"dim": 2, "domain": "box:0,1,0,1", "n": 10, "dt": 0, "steps": 1})J",
                     "bad.json: field 'dt' = 0: the time step must be positive");
  expect_scene_error(R"J({"dim": 2, "domain": "box:0,1,0,1", "n": 10, "dt": -0.5, "steps": 1})J", "field 'dt' = -0.5");
  expect_scene_error(R"J({"dim": 2, "domain": "box:0,1,0,1", "n": 10, "dt": 0.1, "steps": 1, "time": 1})J",
                     "fields 'steps' and 'time' exclude each other");
  expect_scene_error(R"J({"dim": 2, "domain": "box:0,1,0,1", "n": 10, "steps": 1})J", "missing field 'dt'");
  expect_scene_error(R"J({"domain": "box:0,1,0,1", "n": 10, "dt": 1, "steps": 1})J", "missing field 'dim'");
  expect_scene_error(R"J({"dim": 4, "domain": "box:0,1,0,1", "n": 10, "dt": 1, "steps": 1})J",
                     "field 'dim' = 4: fluids run in 2 or 3 dimensions");
  expect_scene_error("{" + base + R"J(, "n": 10, "gravity": [0, -1, 0]})J", "field 'gravity' must be an array of 2 numbers");
  expect_scene_error("{" + base + R"J(, "n": 10, "viscosity": -1})J", "field 'viscosity' = -1");
  expect_scene_error("{" + base + R"J(, "n": 10, "init": "random"})J", "field 'init' = 'random'");
  expect_scene_error("{" + base + R"J(, "n": 10, "color": "heat"})J", "field 'color' = 'heat'");
  expect_scene_error("{" + base + R"J(, "n": 10, "no_slip": ["left"]})J",
                     "field 'no_slip': 'left' is not a boundary part of box:0,1,0,1");
  expect_scene_error(R"J({"dim": 2, "domain": "torus:1", "n": 10, "dt": 1, "steps": 1, "no_slip": ["walls"]})J",
                     "a torus has no walls");
  expect_scene_error(R"J({"dim": 2, "domain": "ball:1", "n": 10, "dt": 1, "steps": 1})J", "unknown domain kind 'ball'");
  expect_scene_error(R"J({"dim": 2, "domain": "box:0,1", "n": 10, "dt": 1, "steps": 1})J",
                     "field 'domain': --domain box:0,1: a box in dimension 2 needs 4 numbers");
  expect_scene_error(R"J({"dim": 2, "n": 10, "dt": 1, )J", "bad.json: not valid JSON");
  expect_error("missing.json --out out", "cannot read scene missing.json");
}

TEST_F(FluidTool, OptionErrorsNameTheOption) {
  box_scene();
  expect_error("scene.json --dt 0 --out out", "--dt = 0: the time step must be positive");
  expect_error("scene.json --dt -1 --out out", "--dt = -1: the time step must be positive");
  expect_error("scene.json --n 0 --out out", "--n = 0: the number of particles must be at least 1");
  expect_error("scene.json --steps -2 --out out", "--steps = -2");
  expect_error("scene.json --every 0 --out out", "--every = 0");
  expect_error("scene.json --color heat --out out", "--color = 'heat'");
  const auto r = run("fluid scene.json --steps 2 --time 1 --out out");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(run("fluid scene.json").status, 0);  // --out is required
}

TEST_F(FluidTool, FieldValuesAreCheckedAtTheParticles) {
  expect_scene_error("{" + base + R"J(, "n": 20, "density": "sqrt(x - 0.5)"})J",
                     "field 'density' = 'sqrt(x - 0.5)' is nan at (");
  expect_scene_error("{" + base + R"J(, "n": 20, "temperature": "1/(x - x)"})J", "field 'temperature' = '1/(x - x)' is inf");
  expect_scene_error("{" + base + R"J(, "n": 20, "density": "x - 0.5"})J", "a density must be positive");
  expect_scene_error("{" + base + R"J(, "n": 20, "phase": "x"})J", "a phase is a whole number");
}

TEST_F(FluidTool, ParticleFileErrorsNameTheLine) {
  write("p.txt", "# x y vx vy\n0.2 0.2 0 0\n1.5 0.5 0 0\n");
  expect_scene_error("{" + base + R"J(, "particles": "p.txt"})J", "p.txt line 3: particle (1.5, 0.5) is outside the domain");
  write("p.txt", "0.2 0.2 0 0\n0.5 nan 0 0\n");
  expect_scene_error("{" + base + R"J(, "particles": "p.txt"})J", "p.txt line 2: column 2 'nan' is not finite");
  write("p.txt", "0.2 0.2 0 0\n0.5 0.5 0\n");
  expect_scene_error("{" + base + R"J(, "particles": "p.txt"})J", "p.txt line 2: 3 columns");
  write("p.txt", "0.2 0.2 0 0 -1\n");
  expect_scene_error("{" + base + R"J(, "particles": "p.txt"})J", "p.txt line 1: density -1 is not positive");
  write("p.txt", "0.2 0.2 0 0\n");
  expect_scene_error("{" + base + R"J(, "n": 5, "particles": "p.txt"})J", "the particles file");
  expect_scene_error("{" + base + R"J(, "particles": "none.txt"})J", "cannot read particles");
}

TEST_F(FluidTool, PngNeedsTwoDimensions) {
  write("s3.json", R"J({"dim": 3, "domain": "box:0,1,0,1,0,1", "n": 20, "dt": 0.01, "steps": 1})J");
  expect_error("s3.json --png --out out", "--png draws 2D frames only");
}

/// Checks one frame against the particles: n vertex cells first, every
/// array of the layout present, and (2D box) one polygon per particle.
void check_frame(const pdm_test::VtpContent& c, std::size_t n, int dim) {
  EXPECT_EQ(c.verts, n);
  for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(c.vert_connectivity[i], double(i));
  for (const char* name : {"velocity", "pressure", "density", "temperature", "phase", "volume", "particle"})
    EXPECT_EQ(c.point_data.count(name), 1u) << name;
  EXPECT_EQ(c.point_data.at("velocity").components, 3);
  if (dim == 2) {
    EXPECT_EQ(c.polys, n);
    EXPECT_EQ(c.points, n + c.poly_connectivity.size());
    // Each polygon's corners carry the index of their particle, in order.
    const auto& id = c.point_data.at("particle").values;
    for (std::size_t k = 0; k < c.polys; ++k) {
      const auto begin = std::size_t(k ? c.poly_offsets[k - 1] : 0), end = std::size_t(c.poly_offsets[k]);
      for (std::size_t m = begin; m < end; ++m) EXPECT_EQ(id[std::size_t(c.poly_connectivity[m])], double(k));
    }
  } else {
    EXPECT_EQ(c.polys, 0u);
    EXPECT_EQ(c.points, n);
  }
}

TEST_F(FluidTool, ShortRunWritesOutputsThatParse) {
  box_scene();
  const auto r = run("fluid scene.json --every 2 --png --color vorticity --out out");
  ASSERT_EQ(r.status, 0) << r.err;
  const fs::path out = dir / "out";
  // energy.csv: the exact header, rows for steps 0..3.
  const std::string energy = slurp(out / "energy.csv");
  const auto header_end = energy.find('\n');
  EXPECT_EQ(energy.substr(0, header_end),
            "step,time,kinetic_energy,max_volume_error,divergence,momentum_x,momentum_y,seconds");
  const Rows rows = read_rows(energy.substr(header_end + 1), ',');
  ASSERT_EQ(rows.size(), 4u);
  for (std::size_t s = 0; s < rows.size(); ++s) {
    ASSERT_EQ(rows[s].size(), 8u);
    EXPECT_EQ(rows[s][0], double(s));
    EXPECT_NEAR(rows[s][1], 0.01 * double(s), 1e-15);
    EXPECT_GT(rows[s][2], 0);  // the vortex has energy
    EXPECT_LE(rows[s][3], 1e-3 * (1 + 1e-9)) << "max volume error above the capacity tolerance";
    if (s > 0) {
      EXPECT_LE(rows[s][4], 1e-10) << "divergence after the projection relative to before";
    }
  }
  EXPECT_TRUE(std::isnan(rows[0][4]));  // no projection at step 0
  // final.txt: x y vx vy p rho volume per particle.
  const Rows final_rows = read_rows(slurp(out / "final.txt"));
  ASSERT_EQ(final_rows.size(), 40u);
  double volume = 0, energy_final = 0;
  for (const auto& f : final_rows) {
    ASSERT_EQ(f.size(), 7u);
    EXPECT_TRUE(f[0] > 0 && f[0] < 1 && f[1] > 0 && f[1] < 1);
    volume += f[6];
    energy_final += 0.5 * f[5] * f[6] * (f[2] * f[2] + f[3] * f[3]);  // ½ ρ V |v|² ≈ ½ m |v|²
  }
  EXPECT_NEAR(volume, 1.0, 1e-12);  // Σ V_i = |Ω|
  EXPECT_NEAR(energy_final, rows.back()[2], 2e-3 * rows.back()[2]);  // V_i = V̄_i within the tolerance
  // fluid.pvd lists frames 0, 2 and 3 (the last step) with their times.
  const auto frames = pdm_test::read_pvd((out / "fluid.pvd").string());
  ASSERT_EQ(frames.size(), 3u);
  const std::vector<std::string> names{"frame_000000", "frame_000002", "frame_000003"};
  for (std::size_t k = 0; k < frames.size(); ++k) {
    EXPECT_EQ(frames[k].file, names[k] + ".vtp");
    EXPECT_TRUE(fs::is_regular_file(out / (names[k] + ".png"))) << names[k];
  }
  EXPECT_NEAR(frames[1].time, 0.02, 1e-15);
  EXPECT_NEAR(frames[2].time, 0.03, 1e-15);
  for (const auto& f : frames) {
    pdm_test::VtpContent c;
    ASSERT_NO_THROW(c = pdm_test::read_vtp((out / f.file).string())) << f.file;
    check_frame(c, 40, 2);
  }
  // The last frame holds the final state.
  const auto c = pdm_test::read_vtp((out / frames.back().file).string());
  for (std::size_t i = 0; i < 40; ++i) {
    EXPECT_EQ(c.coordinates[3 * i], final_rows[i][0]);
    EXPECT_EQ(c.coordinates[3 * i + 1], final_rows[i][1]);
    EXPECT_EQ(c.point_data.at("velocity").values[3 * i], final_rows[i][2]);
    EXPECT_EQ(c.point_data.at("pressure").values[i], final_rows[i][4]);
    EXPECT_EQ(c.point_data.at("volume").values[i], final_rows[i][6]);
  }
  // Progress on stderr: one line per step.
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 3) << r.err;
  EXPECT_NE(r.out.find("fluid.pvd"), std::string::npos) << r.out;
}

TEST_F(FluidTool, OverridesAndQuiet) {
  write("s.json", R"J({"dim": 2, "domain": "torus:1", "n": 500, "dt": 0.5, "time": 10,
    "velocity": ["-cos(2*pi*x)*sin(2*pi*y)", "sin(2*pi*x)*cos(2*pi*y)"]})J");
  const auto r = run("fluid s.json --n 30 --dt 0.01 --steps 2 --every 5 --quiet --out out");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_EQ(read_rows(slurp(dir / "out" / "final.txt")).size(), 30u);
  const Rows rows = energy_rows(dir / "out" / "energy.csv");
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_NEAR(rows[2][1], 0.02, 1e-15);
  // --time: ceil(0.025 / 0.01) = 3 steps.
  ASSERT_EQ(run("fluid s.json --n 30 --dt 0.01 --time 0.025 --quiet --out t").status, 0);
  EXPECT_EQ(energy_rows(dir / "t" / "energy.csv").size(), 4u);
}

TEST_F(FluidTool, ThreeDimensionalRun) {
  write("s3.json", R"J({"dim": 3, "domain": "box:0,1,0,1,0,1", "n": 30, "dt": 0.01, "steps": 2,
    "velocity": ["0", "0", "sin(pi*x)"], "gravity": [0, 0, -1]})J");
  const auto r = run("fluid s3.json --every 1 --quiet --out out");
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string energy = slurp(dir / "out" / "energy.csv");
  EXPECT_EQ(energy.substr(0, energy.find('\n')),
            "step,time,kinetic_energy,max_volume_error,divergence,momentum_x,momentum_y,momentum_z,seconds");
  const Rows final_rows = read_rows(slurp(dir / "out" / "final.txt"));
  ASSERT_EQ(final_rows.size(), 30u);
  for (const auto& f : final_rows) EXPECT_EQ(f.size(), 9u);
  const auto frames = pdm_test::read_pvd((dir / "out" / "fluid.pvd").string());
  ASSERT_EQ(frames.size(), 3u);
  for (const auto& f : frames) check_frame(pdm_test::read_vtp((dir / "out" / f.file).string()), 30, 3);
}

TEST_F(FluidTool, ParticlesFileKeepsItsOrderAndValues) {
  // A 4x4 grid listed in a scrambled order, with velocities and densities.
  std::ostringstream text;
  text << std::setprecision(17);
  std::vector<std::vector<double>> rows;
  for (int k = 0; k < 16; ++k) {
    const int m = (k * 7) % 16;
    rows.push_back({0.125 + 0.25 * (m % 4), 0.125 + 0.25 * (m / 4), 0.1 * k, -0.05 * k, 1.0 + k % 3});
    text << rows.back()[0] << " " << rows.back()[1] << " " << rows.back()[2] << " " << rows.back()[3] << " "
         << rows.back()[4] << "\n";
  }
  write("p.txt", text.str());
  write("s.json", R"J({"dim": 2, "domain": "box:0,1,0,1", "dt": 0.01, "steps": 0, "particles": "p.txt"})J");
  const auto r = run("fluid s.json --quiet --out out");
  ASSERT_EQ(r.status, 0) << r.err;
  const Rows final_rows = read_rows(slurp(dir / "out" / "final.txt"));
  ASSERT_EQ(final_rows.size(), 16u);
  for (std::size_t i = 0; i < 16; ++i) {
    EXPECT_EQ(final_rows[i][0], rows[i][0]);  // no step: the particles where the file put them
    EXPECT_EQ(final_rows[i][1], rows[i][1]);
    EXPECT_EQ(final_rows[i][2], rows[i][2]);
    EXPECT_EQ(final_rows[i][3], rows[i][3]);
    EXPECT_EQ(final_rows[i][5], rows[i][4]);                 // rho
    EXPECT_NEAR(final_rows[i][6], 1.0 / 16, 1e-3 / 16);      // V_i = |Ω|/n
  }
}

TEST_F(FluidTool, ResultsDoNotDependOnTheThreadCount) {
  box_scene();
  ASSERT_EQ(run("fluid scene.json --quiet --threads 1 --out one").status, 0);
  ASSERT_EQ(run("fluid scene.json --quiet --threads 2 --out two").status, 0);
  EXPECT_EQ(slurp(dir / "one" / "final.txt"), slurp(dir / "two" / "final.txt"));
  EXPECT_EQ(slurp(dir / "one" / "frame_000003.vtp"), slurp(dir / "two" / "frame_000003.vtp"));
}

TEST_F(FluidTool, EveryShippedSceneRuns) {
  // Each scene as shipped, with fewer particles and steps to keep the test short.
  const fs::path scenes = fs::path(PDM_SOURCE_DIR) / "examples" / "scenes";
  int count = 0;
  for (const auto& e : fs::directory_iterator(scenes)) {
    if (e.path().extension() != ".json") continue;
    ++count;
    const std::string name = e.path().stem().string();
    const bool three_d = name.find("3d") != std::string::npos;
    const auto r = run("fluid '" + e.path().string() + "' --n " + (three_d ? "60" : "300") +
                       " --steps 2 --every 1 --quiet --out '" + name + "'" + (three_d ? "" : " --png"));
    EXPECT_EQ(r.status, 0) << name << ": " << r.err;
    EXPECT_EQ(energy_rows(dir / name / "energy.csv").size(), 3u) << name;
  }
  EXPECT_EQ(count, 9);
}

}  // namespace
