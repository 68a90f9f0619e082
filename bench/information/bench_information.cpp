// Information benchmarks: Fig. 6 of Charrow et al. 2015 (time per beam vs cells per beam for
// CSQMI exact / banded, MI exact / banded and FSMI), whole 400-beam poses on a real map
// (traversal included), 10-pose actions, and scaling to two threads.
// One run prints everything; --out DIR also writes fig6.csv and fig6.svg there.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <functional>
#include <limits>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "csqmi/core/pose.hpp"
#include "csqmi/information/action_information.hpp"
#include "csqmi/information/beam_caster.hpp"
#include "csqmi/information/beam_csqmi.hpp"
#include "csqmi/information/beam_mi.hpp"
#include "legacy_beam_step_loop.hpp"
#ifdef CSQMI_BENCH_HAVE_IO
#include "bench_stats.hpp"
#include "csqmi/io/map_export.hpp"
#endif

using namespace csqmi::information;
namespace mp = csqmi::mapping;
using Clock = std::chrono::steady_clock;

namespace {
using csqmi::bench::median;

double seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

/// --cpu-time: time with the calling thread's CPU clock (leaves out time spent waiting for a core
/// on a loaded machine); the default is the wall clock. Used by the single-thread figures.
bool g_cpu_time = false;
double nowSeconds() {
  if (g_cpu_time) {
    timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
  }
  return std::chrono::duration<double>(Clock::now().time_since_epoch()).count();
}

/// The traversal and castBeamCells as they were before BeamWalker (commit 1155ba3), so that
/// --traversal-ab can time them against the current ones in the same process.
namespace legacy {
using csqmi::test::legacy::forEachBeamCell;
/// castBeamCells as it was (commit 1155ba3): the step loop above with the one-block accessor.
size_t castBeamCells(const mp::OccupancyMap& map, mp::OccupancyMap::ConstAccessor& acc,
                     const Eigen::Vector3d& W_origin, const Eigen::Vector3d& W_dir, double z_max_m,
                     CastBeam* out) {
  out->clear();
  float last_lo = 0.0f;
  double last_p = 0.5;
  forEachBeamCell(W_origin, W_dir, z_max_m, map.resolution(),
                  [&](const mp::VoxelKey& k, double t_enter, double t_exit) {
                    const float* lo = acc.findLogOdds(k);
                    double o = 0.5;
                    if (lo != nullptr) {
                      if (*lo != last_lo) {
                        last_lo = *lo;
                        last_p = mp::probabilityFromLogOdds(*lo);
                      }
                      o = last_p;
                    }
                    out->cells.push_back(BeamSample{0.5 * (t_enter + t_exit), o});
                    out->keys.push_back(mp::packKey(k));
                  });
  return out->cells.size();
}
}  // namespace legacy

volatile double g_sink = 0.0;

/// Median over `reps` runs of the time per call of f(i) over `count` items (seconds per item).
double timePerItem(size_t count, int reps, const std::function<double(size_t)>& f) {
  std::vector<double> t;
  for (int r = 0; r < reps; ++r) {
    double acc = 0.0;
    const auto a = Clock::now();
    for (size_t i = 0; i < count; ++i) acc += f(i);
    const auto b = Clock::now();
    g_sink = g_sink + acc;
    t.push_back(seconds(a, b) / static_cast<double>(count));
  }
  return median(t);
}

struct Fig6Row {
  int cells;
  double t[5];       // seconds per beam: csqmi exact, csqmi banded, mi exact, mi banded, fsmi
  double err_csqmi;  // max relative error banded vs exact
  double err_mi;     // max relative error banded MI (1 node/sigma) vs exact MI (4 nodes/sigma)
  double t_mi_banded_fine;  // banded MI at the default 4 nodes/sigma
};

const char* kMethods[5] = {"csqmi_exact", "csqmi_banded", "mi_exact", "mi_banded", "fsmi"};

void writeSvg(const std::string& path, const std::vector<Fig6Row>& rows) {
  const double W = 640, H = 420, L = 70, R = 150, T = 20, B = 50;
  double tmin = 1e9, tmax = 0;
  for (const auto& r : rows)
    for (double t : r.t) {
      tmin = std::min(tmin, t);
      tmax = std::max(tmax, t);
    }
  const double lx0 = std::log10(rows.front().cells), lx1 = std::log10(rows.back().cells);
  const double ly0 = std::floor(std::log10(tmin)), ly1 = std::ceil(std::log10(tmax));
  auto X = [&](double c) { return L + (std::log10(c) - lx0) / (lx1 - lx0) * (W - L - R); };
  auto Y = [&](double t) { return H - B - (std::log10(t) - ly0) / (ly1 - ly0) * (H - T - B); };
  const char* colors[5] = {"#d62728", "#ff7f0e", "#1f77b4", "#17becf", "#2ca02c"};
  std::ofstream f(path);
  f << "<svg xmlns='http://www.w3.org/2000/svg' width='" << W << "' height='" << H
    << "' font-family='sans-serif' font-size='12'>\n<rect width='100%' height='100%' "
       "fill='white'/>\n";
  for (double e = ly0; e <= ly1; e += 1) {
    f << "<line x1='" << L << "' x2='" << W - R << "' y1='" << Y(std::pow(10, e)) << "' y2='"
      << Y(std::pow(10, e)) << "' stroke='#ddd'/>\n<text x='" << L - 8 << "' y='"
      << Y(std::pow(10, e)) + 4 << "' text-anchor='end'>1e" << static_cast<int>(e) << " s</text>\n";
  }
  for (const auto& r : rows) {
    f << "<text x='" << X(r.cells) << "' y='" << H - B + 18 << "' text-anchor='middle'>" << r.cells
      << "</text>\n";
  }
  f << "<text x='" << (L + W - R) / 2 << "' y='" << H - 12
    << "' text-anchor='middle'>cells per beam</text>\n";
  f << "<rect x='" << L << "' y='" << T << "' width='" << W - L - R << "' height='" << H - T - B
    << "' fill='none' stroke='black'/>\n";
  for (int m = 0; m < 5; ++m) {
    f << "<polyline fill='none' stroke-width='2' stroke='" << colors[m] << "' points='";
    for (const auto& r : rows) f << X(r.cells) << "," << Y(r.t[m]) << " ";
    f << "'/>\n<text x='" << W - R + 10 << "' y='" << T + 20 + 18 * m << "' fill='" << colors[m]
      << "'>" << kMethods[m] << "</text>\n";
  }
  f << "<text x='" << W - R + 10 << "' y='" << T + 130
    << "' fill='#555'>time per beam</text>\n</svg>\n";
}

/// Free cells of the map at heights in [z0, z1] whose 26 neighbours are known free too (a sensor
/// standing in explored space), as sensor positions (cell centres).
std::vector<Eigen::Vector3d> freePositions(const mp::OccupancyMap& map, double z0, double z1,
                                           size_t want, std::mt19937& g) {
  std::vector<Eigen::Vector3d> all;
  auto isFree = [&](const mp::VoxelKey& k) {
    const float* lo = map.findLogOdds(k);
    return lo != nullptr && map.stateOfLogOdds(*lo) == mp::CellState::kFree;
  };
  map.forEachKnown([&](const mp::VoxelKey& k, float lo) {
    const Eigen::Vector3d c = map.keyToCenter(k);
    if (map.stateOfLogOdds(lo) != mp::CellState::kFree || c.z() < z0 || c.z() > z1) return;
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz)
          if (!isFree(mp::VoxelKey(k.x + dx, k.y + dy, k.z + dz))) return;
    all.push_back(c);
  });
  std::shuffle(all.begin(), all.end(), g);
  if (all.size() > want) all.resize(want);
  return all;
}

}  // namespace

int main(int argc, char** argv) {
  std::string out_dir;
  bool fig6 = true;
  bool traversal_ab = false;
  std::string map_path = std::string(CSQMI_DATA_DIR) + "/worlds/geb079.bt";
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--out") && i + 1 < argc)
      out_dir = argv[++i];
    else if (!std::strcmp(argv[i], "--map") && i + 1 < argc)
      map_path = argv[++i];
    else if (!std::strcmp(argv[i], "--no-fig6"))
      fig6 = false;
    else if (!std::strcmp(argv[i], "--cpu-time"))
      g_cpu_time = true;
    else if (!std::strcmp(argv[i], "--traversal-ab"))
      traversal_ab = true;
    else {
      std::fprintf(stderr,
                   "usage: bench_information [--out DIR] [--map FILE.bt] [--no-fig6] [--cpu-time] "
                   "[--traversal-ab]\n");
      return 2;
    }
  }
  std::printf("csqmi information benchmarks (medians; %u hardware threads)\n\n",
              std::thread::hardware_concurrency());

  // ---- Fig. 6: time per beam vs cells per beam ----
  std::printf(
      "Fig. 6: time per beam, 0.1 m cells, occupancy uniform in [0, 0.3], sigma 0.03 m, "
      "z_max = last cell\n");
  std::printf("%6s %12s %12s %12s %12s %12s %10s %10s %9s %9s\n", "cells", "csqmi_ex[us]",
              "csqmi_bd[us]", "mi_ex[us]", "mi_bd[us]", "fsmi[us]", "miBd/csBd", "err_cs", "err_mi",
              "miBd4[us]");
  std::mt19937 g(6);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Fig6Row> rows;
  for (int cells : {10, 20, 50, 100, 200, 500, 1000}) {
    if (!fig6) break;
    const size_t nb = 64;
    std::vector<std::vector<BeamSample>> beams(nb);
    // Occupancy uniform in [0, 0.3]: long beams keep a non-negligible pass-through probability
    // (with o uniform in [0, 1] every beam is over after ~350 cells, see beam_support.hpp).
    for (auto& b : beams)
      for (int i = 0; i < cells; ++i) b.push_back({0.05 + 0.1 * i, 0.3 * u(g)});
    BeamParams p;
    p.z_min_m = 0.0;
    p.z_max_m = 0.05 + 0.1 * (cells - 1);
    CsqmiOptions ce, cb;
    ce.method = CsqmiMethod::kExact;
    MiOptions me, mb, mb4;
    me.method = MiMethod::kExact;  // 4 nodes per sigma: the accurate reference
    mb.nodes_per_sigma = 1.0;      // coarsest setting within 1e-3 (fair to MI)
    FsmiOptions fo;
    Fig6Row row{cells, {}, 0.0, 0.0, 0.0};
    // Fewer items for the quadratic methods on long beams, so that one run stays short.
    const size_t nq = cells >= 500 ? 4 : (cells >= 200 ? 16 : nb);
    const int reps = 7;
    auto beam = [&](size_t i) -> const std::vector<BeamSample>& { return beams[i % nb]; };
    row.t[0] = timePerItem(
        nq, reps, [&](size_t i) { return beamCsqmi<double>(beam(i).data(), cells, p, ce).nats; });
    row.t[1] = timePerItem(nb * 8, reps, [&](size_t i) {
      return beamCsqmi<double>(beam(i).data(), cells, p, cb).nats;
    });
    row.t[2] = timePerItem(std::min<size_t>(nq, 8), cells >= 500 ? 3 : reps,
                           [&](size_t i) { return beamMi(beam(i).data(), cells, p, me); });
    row.t[3] =
        timePerItem(nb, reps, [&](size_t i) { return beamMi(beam(i).data(), cells, p, mb); });
    row.t[4] =
        timePerItem(nb, reps, [&](size_t i) { return beamFsmi(beam(i).data(), cells, p, fo); });
    row.t_mi_banded_fine =
        timePerItem(nb, 3, [&](size_t i) { return beamMi(beam(i).data(), cells, p, mb4); });
    for (size_t i = 0; i < std::min<size_t>(nb, 16); ++i) {
      const double e = beamCsqmi<double>(beams[i].data(), cells, p, ce).nats;
      const double b = beamCsqmi<double>(beams[i].data(), cells, p, cb).nats;
      if (e > 0) row.err_csqmi = std::max(row.err_csqmi, std::abs(b - e) / e);
      if (i < 4) {
        const double me_v = beamMi(beams[i].data(), cells, p, me);
        const double mb_v = beamMi(beams[i].data(), cells, p, mb);
        if (me_v > 0) row.err_mi = std::max(row.err_mi, std::abs(mb_v - me_v) / me_v);
      }
    }
    std::printf("%6d %12.3f %12.3f %12.1f %12.3f %12.3f %10.1f %10.2e %9.2e %9.3f\n", cells,
                row.t[0] * 1e6, row.t[1] * 1e6, row.t[2] * 1e6, row.t[3] * 1e6, row.t[4] * 1e6,
                row.t[3] / row.t[1], row.err_csqmi, row.err_mi, row.t_mi_banded_fine * 1e6);
    rows.push_back(row);
  }
  if (!out_dir.empty() && !rows.empty()) {
    std::ofstream csv(out_dir + "/fig6.csv");
    csv << "cells,csqmi_exact_s,csqmi_banded_s,mi_exact_s,mi_banded_s,fsmi_s,mi_banded_4nps_s,"
           "csqmi_banded_max_rel_err,mi_banded_max_rel_err\n";
    for (const auto& r : rows) {
      csv << r.cells;
      for (double t : r.t) csv << "," << t;
      csv << "," << r.t_mi_banded_fine << "," << r.err_csqmi << "," << r.err_mi << "\n";
    }
    writeSvg(out_dir + "/fig6.svg", rows);
    std::printf("wrote %s/fig6.csv and %s/fig6.svg\n", out_dir.c_str(), out_dir.c_str());
  }

  // ---- whole poses on a real map (geb079, 0.08 m) and a synthetic 0.1 m map ----
  std::vector<std::pair<std::string, mp::OccupancyMap>> maps;
#ifdef CSQMI_BENCH_HAVE_IO
  // The .bt stores only max-likelihood states: free leaves get clamp_min. OctoMap's 0.1192 and a
  // more confident 0.03 (see docs/information.md on gamma vs. the free probability).
  for (const double clamp_min : {0.1192, 0.03}) {
    try {
      const auto a = Clock::now();
      mp::OccupancyParams occ;
      occ.clamp_min = clamp_min;
      mp::OccupancyMap m = csqmi::io::importBt(map_path, occ);
      char name[64];
      std::snprintf(name, sizeof name, " (free cells p = %.4f)", clamp_min);
      std::printf("\nmap %s: %zu known cells, %.3f m, loaded in %.2f s; free cells at p = %.4f\n",
                  map_path.c_str(), m.numKnown(), m.resolution(), seconds(a, Clock::now()),
                  clamp_min);
      maps.emplace_back(map_path + name, std::move(m));
    } catch (const std::exception& e) {
      std::printf("\ncould not load %s (%s)\n", map_path.c_str(), e.what());
    }
  }
#endif
  {
    // Synthetic, 0.1 m: a 20 x 20 x 3 m building of 4 m rooms with occupied walls, floor and
    // ceiling; the interior free (p = 0.03) with 15% unknown cells.
    mp::OccupancyMap m;
    std::mt19937 gs(1);
    const float free_lo = static_cast<float>(std::log(0.03 / 0.97));
    for (int x = 0; x < 200; ++x)
      for (int y = 0; y < 200; ++y)
        for (int z = 0; z < 30; ++z) {
          const bool wall = x % 40 == 0 || y % 40 == 0 || z == 0 || z == 29;
          if (!wall && u(gs) < 0.15) continue;
          m.setLogOdds(mp::VoxelKey(x, y, z), wall ? 3.5f : free_lo);
        }
    std::printf("\nmap synthetic rooms: %zu known cells, %.3f m\n", m.numKnown(), m.resolution());
    maps.emplace_back("synthetic rooms 0.1 m", std::move(m));
  }
  const SensorModel rgbd = SensorModel::rgbd();
  for (const auto& [map_name, map] : maps) {
    std::printf("\n== %s ==\n", map_name.c_str());
    std::mt19937 gp(3);
    const auto positions = freePositions(map, 0.3, 1.5, 2000, gp);
    std::vector<csqmi::Pose> poses;
    for (const auto& c : positions)
      poses.push_back(csqmi::makePoseXYZYaw(c.x(), c.y(), c.z(), 2 * M_PI * u(gp)));
    std::printf(
        "%zu sensor poses at free cells 0.3-1.5 m high with 26 free neighbours, random "
        "yaw, rgbd (400 beams, 0.5-4.5 m)\n",
        poses.size());
    if (poses.empty()) continue;
    ActionConfig cfg;
    cfg.record_used_beams = false;
    const ActionEvaluator eval(rgbd, cfg);
    if (traversal_ab) {
      // Same process, same beams, same visitor (block lookup + sum of log-odds and distances),
      // old and new traversal alternating; median of 9 rounds each and the median of the
      // per-round ratios. Also checks that both visit the same cells at the same distances.
      auto run = [&](auto traverse, double* checksum) {
        mp::OccupancyMap::ConstAccessor acc(map);
        double sum = 0.0;
        const double a = nowSeconds();
        for (const auto& T : poses)
          for (const auto& d : rgbd.S_directions)
            traverse(T.translation(), Eigen::Vector3d(T.linear() * d),
                     [&](const mp::VoxelKey& k, double t0, double t1) {
                       const float* lo = acc.findLogOdds(k);
                       sum += (lo ? *lo : 0.0f) + t0 + 0.5 * t1 + 1e-3 * (k.x - k.y + k.z);
                     });
        *checksum = sum;
        return nowSeconds() - a;
      };
      auto oldT = [&](const Eigen::Vector3d& o, const Eigen::Vector3d& d, auto&& f) {
        legacy::forEachBeamCell(o, d, 4.5, map.resolution(), f);
      };
      auto newT = [&](const Eigen::Vector3d& o, const Eigen::Vector3d& d, auto&& f) {
        mp::BeamWalker w;
        for (bool ok = w.start(o, d, 4.5, map.resolution()); ok; ok = w.advance())
          f(w.key(), w.tEnter(), w.tExit());
      };
      // castBeamCells, old (step loop + one-block accessor) vs new (walker, prefetched chunks).
      auto runCast = [&](bool use_new, double* checksum) {
        mp::OccupancyMap::ConstAccessor acc(map);
        CastBeam cb;
        double sum = 0.0;
        const double a = nowSeconds();
        for (const auto& T : poses)
          for (const auto& d : rgbd.S_directions) {
            const Eigen::Vector3d dir = T.linear() * d;
            if (use_new)
              castBeamCells(map, acc, T.translation(), dir, 4.5, &cb);
            else
              legacy::castBeamCells(map, acc, T.translation(), dir, 4.5, &cb);
            for (const BeamSample& c : cb.cells) sum += c.occupancy + c.range_m;
          }
        *checksum = sum;
        return nowSeconds() - a;
      };
      std::vector<double> to, tn, ratio, co_t, cn_t, cratio;
      double co = 0, cn = 0, cco = 0, ccn = 0;
      for (int r = 0; r < 9; ++r) {
        to.push_back(run(oldT, &co));
        tn.push_back(run(newT, &cn));
        ratio.push_back(to.back() / tn.back());
        co_t.push_back(runCast(false, &cco));
        cn_t.push_back(runCast(true, &ccn));
        cratio.push_back(co_t.back() / cn_t.back());
      }
      const double beams = static_cast<double>(poses.size() * rgbd.numBeams());
      std::printf(
          "traversal A/B (+ block lookup): old %.3f, new %.3f M beams/s, new/old speed %.2fx "
          "(median of per-round ratios), %s\n",
          beams / median(to) / 1e6, beams / median(tn) / 1e6, median(ratio),
          co == cn ? "identical checksums" : "CHECKSUMS DIFFER");
      std::printf(
          "castBeamCells A/B:             old %.3f, new %.3f M beams/s, new/old speed %.2fx "
          "(median of per-round ratios), %s\n",
          beams / median(co_t) / 1e6, beams / median(cn_t) / 1e6, median(cratio),
          cco == ccn ? "identical checksums" : "CHECKSUMS DIFFER");
      continue;  // --traversal-ab runs only this comparison
    }
    {  // traversal alone (castBeamCells: mapping's traversal + ConstAccessor)
      mp::OccupancyMap::ConstAccessor acc(map);
      CastBeam cb;
      size_t cells = 0;
      std::vector<double> t;
      for (int r = 0; r < 5; ++r) {
        const double a = nowSeconds();
        for (const auto& T : poses)
          for (const auto& d : rgbd.S_directions)
            cells += castBeamCells(map, acc, T.translation(), T.linear() * d, 4.5, &cb);
        t.push_back(nowSeconds() - a);
      }
      const double beams = static_cast<double>(poses.size() * rgbd.numBeams());
      std::printf("traversal only:                %8.3f M beams/s  (%.1f cells per beam)\n",
                  beams / median(t) / 1e6, static_cast<double>(cells) / (5 * beams));
    }
    auto posesPerSecond = [&](const ActionEvaluator& ev, const char* label) {
      std::vector<double> t;
      size_t used = 0, total = 0, cells = 0;
      for (int r = 0; r < 5; ++r) {
        const double a = nowSeconds();
        double acc = 0;
        for (const auto& T : poses) {
          const ActionResult res = ev.evaluatePose(map, csqmi::SensorPose(T));
          acc += res.nats;
          used += res.beams_used;
          total += res.beams_total;
          cells += res.cells_traversed;
        }
        t.push_back(nowSeconds() - a);
        g_sink = g_sink + acc;
      }
      const double beams = static_cast<double>(poses.size() * rgbd.numBeams());
      std::printf(
          "%-30s %8.3f M beams/s  (%.3f ms per pose, %.1f%% of beams kept, %.1f cells "
          "cast per beam)\n",
          label, beams / median(t) / 1e6, 1e3 * median(t) / poses.size(),
          100.0 * static_cast<double>(used) / static_cast<double>(total),
          static_cast<double>(cells) / static_cast<double>(total));
      return beams / median(t);
    };
    const double bps = posesPerSecond(eval, "pose, Alg. 1 + banded CSQMI:");
    ActionConfig with_own = cfg;
    with_own.skip_sensor_cell = false;
    posesPerSecond(ActionEvaluator(rgbd, with_own), "pose, sensor cell kept:");
    ActionConfig all = cfg;
    all.compute_independent_sum = true;
    posesPerSecond(ActionEvaluator(rgbd, all), "pose, + independence sum:");
    ActionConfig eps = cfg;
    eps.csqmi.early_stop_epsilon = 1e-6;
    posesPerSecond(ActionEvaluator(rgbd, eps), "pose, early stop 1e-6:");

    // 10-pose actions: 10 random poses (views rarely overlap: the expensive case), and 10 poses
    // that are neighbours in x order (overlapping views, as along a path).
    auto timeActions = [&](const std::vector<csqmi::Pose>& order, const char* label) {
      std::vector<std::vector<csqmi::Pose>> actions;
      for (size_t i = 0; i + 10 <= order.size() && actions.size() < 100; i += 10)
        actions.emplace_back(order.begin() + i, order.begin() + i + 10);
      std::vector<double> t;
      size_t used = 0, total = 0;
      for (int r = 0; r < 5; ++r) {
        const double a = nowSeconds();
        double acc = 0;
        for (const auto& act : actions) {
          const ActionResult res = eval.evaluate(map, csqmi::sensorPoses(act));
          acc += res.nats;
          used += res.beams_used;
          total += res.beams_total;
        }
        t.push_back((nowSeconds() - a) / actions.size());
        g_sink = g_sink + acc;
      }
      std::printf("%-30s %8.3f ms per action (%.1f%% of beams kept; median of 5 x %zu)\n", label,
                  1e3 * median(t), 100.0 * static_cast<double>(used) / static_cast<double>(total),
                  actions.size());
    };
    timeActions(poses, "action, 10 random poses:");
    std::vector<csqmi::Pose> by_x = poses;
    std::sort(by_x.begin(), by_x.end(), [](const csqmi::Pose& a, const csqmi::Pose& b) {
      return a.translation().x() < b.translation().x();
    });
    timeActions(by_x, "action, 10 nearby poses:");

    {  // two threads, poses split between them
      std::vector<double> t;
      for (int r = 0; r < 5; ++r) {
        const auto a = Clock::now();
        std::vector<std::thread> pool;
        for (int th = 0; th < 2; ++th) {
          pool.emplace_back([&, th] {
            double acc = 0;
            for (size_t i = th; i < poses.size(); i += 2)
              acc += eval.evaluatePose(map, csqmi::SensorPose(poses[i])).nats;
            g_sink = g_sink + acc;
          });
        }
        for (auto& p : pool) p.join();
        t.push_back(seconds(a, Clock::now()));
      }
      const double beams = static_cast<double>(poses.size() * rgbd.numBeams());
      const double bps2 = beams / median(t);
      std::printf(
          "2 threads:                     %8.3f M beams/s  (speed-up %.2fx over 1 thread)\n",
          bps2 / 1e6, bps2 / bps);
    }
  }
  return 0;
}
