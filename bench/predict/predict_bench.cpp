// Station x epoch x satellite evaluations per second: the trench prediction of
// utrench-predict against the simulator's 3D ray tracer and the skymask on the same
// stations and skies, in one run. A city of 6 x 6 blocks (perimeter buildings 12-40 m,
// streets 14-24 m wide); stations every 10 m along the street axes, each with the trench
// of its street as the map would give it.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

#include "predict.hpp"
#include "raytrace.hpp"
#include "scene.hpp"
#include "sky.hpp"
#include "skymask.hpp"

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

struct City {
    ut::sim::Scene scene;
    std::vector<Eigen::Vector3d> antennas;
    std::vector<ut::predict::StationStreet> streets;
    std::vector<std::vector<ut::predict::SkySat>> skies;  // one per epoch
    // The same skies with their station-independent terms, as run_prediction shares them
    // between the stations of a cell.
    std::vector<std::vector<ut::predict::PreparedSat>> prepared;
};

const City &city() {
    static const City built = [] {
        City c;
        std::mt19937_64 rng(3);
        std::uniform_real_distribution<double> h(12.0, 40.0);
        const double block = 80.0, street = 18.0, pitch = block + street;
        std::vector<ut::sim::Building> b;
        for (int i = 0; i < 6; ++i)
            for (int j = 0; j < 6; ++j) {
                const double x0 = i * pitch, y0 = j * pitch;
                ut::sim::Building bb;
                bb.rings = {{{x0, y0}, {x0 + block, y0}, {x0 + block, y0 + block}, {x0, y0 + block}}};
                bb.height_m = h(rng);
                b.push_back(bb);
            }
        c.scene = ut::sim::Scene(b);
        // North-south streets between the block columns.
        for (int i = 0; i < 5; ++i)
            for (double y = 5.0; y < 6 * pitch - 5.0; y += 10.0) {
                const double x = (i + 1) * pitch - street / 2.0;
                c.antennas.emplace_back(x, y, 1.5);
                ut::predict::StationStreet s;
                s.trench = {street / 2.0, street / 2.0, 25.0, 25.0};
                s.street_azimuth_deg = 0.0;
                c.streets.push_back(s);
            }
        ut::gnss::GpsTime t0;
        t0.week = 1900;
        const auto sky = ut::predict::sky_walker(t0, 86400.0, 3600.0);
        const ut::predict::LocalFrame frame(60.17, 24.94, 21.5);
        for (const auto &e : sky) {
            std::vector<ut::predict::SkySat> sats;
            frame.sky(e, 5.0, &sats);
            // Four constellations' worth: the Walker sky turned by 90, 180 and 270 deg.
            const std::size_t n = sats.size();
            for (int k = 1; k < 4; ++k)
                for (std::size_t i = 0; i < n; ++i) {
                    ut::predict::SkySat s = sats[i];
                    s.az_deg = std::fmod(s.az_deg + 90.0 * k, 360.0);
                    s.constellation = static_cast<ut_constellation>(k);
                    sats.push_back(s);
                }
            c.skies.push_back(sats);
            c.prepared.emplace_back();
            ut::predict::prepare_sky(sats.data(), sats.size(), ut::predict::PredictConfig{}, &c.prepared.back());
        }
        return c;
    }();
    return built;
}

void BM_TrenchPrediction(benchmark::State &state) {
    const City &c = city();
    const ut::predict::PredictConfig cfg;
    std::int64_t sats = 0;
    for (auto _ : state)
        for (std::size_t i = 0; i < c.streets.size(); ++i)
            for (const auto &sky : c.prepared) {
                benchmark::DoNotOptimize(ut::predict::predict_epoch(c.streets[i], sky.data(), sky.size(), cfg));
                sats += static_cast<std::int64_t>(sky.size());
            }
    state.SetItemsProcessed(sats);
    state.SetLabel("station x epoch x satellite, counts + DOP + HPL + UTPL");
}
BENCHMARK(BM_TrenchPrediction)->Unit(benchmark::kMillisecond);

// The LOS/NLOS call alone, what the direct-ray trace below answers: ut_classify per satellite.
void BM_TrenchClassifyOnly(benchmark::State &state) {
    const City &c = city();
    std::int64_t sats = 0;
    ut_classification out;
    for (auto _ : state)
        for (std::size_t i = 0; i < c.streets.size(); ++i)
            for (const auto &sky : c.skies) {
                const ut::predict::StationStreet &st = c.streets[i];
                for (const auto &s : sky) {
                    ut_classify(&st.trench, st.street_azimuth_deg, 1.5, st.lateral_offset_m, s.az_deg, s.el_deg, &out);
                    benchmark::DoNotOptimize(out);
                }
                sats += static_cast<std::int64_t>(sky.size());
            }
    state.SetItemsProcessed(sats);
    state.SetLabel("station x epoch x satellite, ut_classify (path, extra path, el01, el12)");
}
BENCHMARK(BM_TrenchClassifyOnly)->Unit(benchmark::kMillisecond);

Eigen::Vector3d direction(const ut::predict::SkySat &s) {
    const double az = s.az_deg * kDeg, el = s.el_deg * kDeg;
    return {std::cos(el) * std::sin(az), std::cos(el) * std::cos(az), std::sin(el)};
}

void BM_RayTraceDirectOnly(benchmark::State &state) {
    const City &c = city();
    std::int64_t sats = 0;
    for (auto _ : state)
        for (const auto &a : c.antennas)
            for (const auto &sky : c.skies) {
                for (const auto &s : sky) {
                    const Eigen::Vector3d u = direction(s);
                    const double hz = std::hypot(u.x(), u.y());
                    benchmark::DoNotOptimize(
                        c.scene.blocked(a, Eigen::Vector2d(u.x() / hz, u.y() / hz), u.z() / hz, 0.0, 2000.0));
                }
                sats += static_cast<std::int64_t>(sky.size());
            }
    state.SetItemsProcessed(sats);
    state.SetLabel("station x epoch x satellite, direct ray blocked or not");
}
BENCHMARK(BM_RayTraceDirectOnly)->Unit(benchmark::kMillisecond);

void BM_RayTraceFull(benchmark::State &state) {
    const City &c = city();
    const ut::sim::TraceOptions opt;
    std::vector<int> visible;
    ut::sim::SatelliteRays rays;
    std::int64_t sats = 0;
    // One station in 60: the full trace is slow, its rate per item is what counts.
    for (auto _ : state)
        for (std::size_t i = 0; i < c.antennas.size(); i += 60) {
            ut::sim::visible_facades(c.scene, c.antennas[i], opt, &visible);
            for (const auto &sky : c.skies) {
                for (const auto &s : sky) ut::sim::trace_satellite(c.scene, c.antennas[i], visible, direction(s), opt, &rays);
                sats += static_cast<std::int64_t>(sky.size());
            }
        }
    state.SetItemsProcessed(sats);
    state.SetLabel("station x epoch x satellite, the simulator's paths (reflections, diffraction)");
}
BENCHMARK(BM_RayTraceFull)->Unit(benchmark::kMillisecond);

void BM_SkymaskThenLookup(benchmark::State &state) {
    const City &c = city();
    std::int64_t sats = 0;
    for (auto _ : state)
        for (const auto &a : c.antennas) {
            const ut::sim::Skymask m = ut::sim::compute_skymask(c.scene, a, 500.0);
            for (const auto &sky : c.skies) {
                for (const auto &s : sky) benchmark::DoNotOptimize(ut::sim::skymask_los(m, s.az_deg, s.el_deg));
                sats += static_cast<std::int64_t>(sky.size());
            }
        }
    state.SetItemsProcessed(sats);
    state.SetLabel("station x epoch x satellite, skymask per station (24 epochs) then LOS lookups");
}
BENCHMARK(BM_SkymaskThenLookup)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
