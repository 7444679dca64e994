// The binary-compatibility rules of ut.h ("Binary compatibility"): the version check,
// struct_size of the versioned structs, reserved fields, and the generic reader of an older
// caller's struct (sdk/core/abi.hpp) on a struct of two versions.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <string>

#include "core/abi.hpp"
#include "solve/synthetic.hpp"
#include "urbantrench/ut.h"

namespace {

TEST(Version, LibraryMatchesHeader) {
    EXPECT_EQ(ut_version_number(), UT_VERSION_NUMBER);
    EXPECT_EQ(UT_VERSION_NUMBER, UT_VERSION_MAJOR * 1000000 + UT_VERSION_MINOR * 1000 + UT_VERSION_PATCH);
    const std::string expected = std::to_string(UT_VERSION_MAJOR) + "." + std::to_string(UT_VERSION_MINOR) +
                                 "." + std::to_string(UT_VERSION_PATCH);
    EXPECT_EQ(std::string(ut_version()), expected);
    EXPECT_STREQ(ut_version(), "0.5.0");  // the CMake project version is read from ut.h
    EXPECT_EQ(ut_version_number(), 5000);
}

TEST(Status, StructVersionHasItsOwnText) {
    EXPECT_EQ(UT_ERR_STRUCT_VERSION, 111);
    EXPECT_STRNE(ut_status_str(UT_ERR_STRUCT_VERSION), ut_status_str(-12345));
    EXPECT_STREQ(ut_status_str(-12345), "unknown status");
}

TEST(SolverConfig, InitFillsStructSizeAndDefaults) {
    ut_solver_config c;
    std::memset(&c, 0xAB, sizeof c);
    ASSERT_EQ(ut_solver_config_init(&c, sizeof c), UT_OK);
    EXPECT_EQ(c.struct_size, sizeof c);
    EXPECT_EQ(c.modes, UT_MODES_ALL);
    EXPECT_EQ(c.elevation_mask_deg, 5.0);
    EXPECT_EQ(c.max_exclusions, 4);
    const ut_solver_config d = ut_solver_config_default();
    EXPECT_EQ(std::memcmp(&c, &d, sizeof c), 0);
    EXPECT_EQ(ut_solver_config_init(nullptr, sizeof c), UT_ERR_NULL_ARGUMENT);
    EXPECT_EQ(ut_solver_config_init(&c, 0), UT_ERR_STRUCT_VERSION);
    EXPECT_EQ(ut_solver_config_init(&c, UT_SOLVER_CONFIG_SIZE_V1 - 1), UT_ERR_STRUCT_VERSION);
    EXPECT_EQ(ut_solver_config_init(&c, UT_STRUCT_SIZE_MAX + 1u), UT_ERR_STRUCT_VERSION);
}

// A caller built against a newer header: its struct is longer; init zeroes the tail and says,
// in struct_size, how much the library knows.
TEST(SolverConfig, InitForANewerCallerZeroesWhatItDoesNotKnow) {
    struct Newer {
        ut_solver_config known;
        double future_field[3];
    } n;
    std::memset(&n, 0xCD, sizeof n);
    ASSERT_EQ(ut_solver_config_init(&n.known, sizeof n), UT_OK);
    EXPECT_EQ(n.known.struct_size, sizeof(ut_solver_config));
    for (double v : n.future_field) EXPECT_EQ(v, 0.0);
}

TEST(SolverConfig, CreateChecksStructSize) {
    ut_solver_config c = ut_solver_config_default();
    ut_solver *s = nullptr;
    for (uint32_t bad : {0u, 1u, static_cast<uint32_t>(UT_SOLVER_CONFIG_SIZE_V1 - 8), UT_STRUCT_SIZE_MAX + 1u,
                         0xFFFFFFFFu}) {
        c.struct_size = bad;
        EXPECT_EQ(ut_solver_create(&c, nullptr, &s), UT_ERR_STRUCT_VERSION) << bad;
        EXPECT_EQ(s, nullptr);
    }
    // Larger than this library's with a zero tail: accepted (the newer fields unused).
    struct Newer {
        ut_solver_config known;
        double future_field[2];
    } n{};
    n.known = ut_solver_config_default();
    n.known.struct_size = sizeof n;
    ASSERT_EQ(ut_solver_create(&n.known, nullptr, &s), UT_OK);
    ut_solver_destroy(s);
    // A newer field set: this library would ignore it, so it refuses.
    n.future_field[1] = 1.0;
    EXPECT_EQ(ut_solver_create(&n.known, nullptr, &s), UT_ERR_STRUCT_VERSION);
    EXPECT_EQ(s, nullptr);
    // The check comes before the range checks.
    c = ut_solver_config_default();
    c.struct_size = 0;
    c.sigma0_m = -1.0;
    EXPECT_EQ(ut_solver_create(&c, nullptr, &s), UT_ERR_STRUCT_VERSION);
    c.struct_size = sizeof c;
    EXPECT_EQ(ut_solver_create(&c, nullptr, &s), UT_ERR_INVALID_CONFIG);
}

TEST(Epoch, InitEmptiesTheEpoch) {
    auto e = std::make_unique<ut_epoch>();
    std::memset(e.get(), 0x5A, sizeof *e);
    ASSERT_EQ(ut_epoch_init(e.get(), sizeof *e), UT_OK);
    EXPECT_EQ(e->struct_size, sizeof *e);
    EXPECT_EQ(e->num_satellites, 0u);
    EXPECT_EQ(e->use_street_override, 0);
    EXPECT_EQ(e->gps_week, 0);
    EXPECT_TRUE(std::isnan(e->heading_deg));
    for (const ut_satellite_obs &o : e->sats) {
        EXPECT_TRUE(std::isnan(o.sigma_m));
        EXPECT_TRUE(std::isnan(o.cn0_dbhz));
        EXPECT_EQ(o.reserved[0], 0.0);
        EXPECT_EQ(o.reserved[1], 0.0);
    }
    EXPECT_EQ(ut_epoch_init(nullptr, sizeof *e), UT_ERR_NULL_ARGUMENT);
    EXPECT_EQ(ut_epoch_init(e.get(), 4), UT_ERR_STRUCT_VERSION);
    EXPECT_EQ(e->struct_size, sizeof *e);  // nothing written on failure
}

class EpochAbi : public ::testing::Test {
  protected:
    void SetUp() override {
        ut_test::Scene sc;
        ut_test::make_epoch(sc, ut_test::robust_sky(sc, 6, 2, 2, 1, true), &e_);
        ASSERT_EQ(ut_solver_create(nullptr, nullptr, &s_), UT_OK);
        ASSERT_EQ(ut_solve(s_, &e_, &r_), UT_OK);
    }
    void TearDown() override { ut_solver_destroy(s_); }
    ut_status solve_all_modes_fail(ut_status expected) {
        const ut_status st = ut_solve(s_, &e_, &r_);
        for (int m = 0; m < UT_NUM_MODES; ++m) EXPECT_EQ(r_.solutions[m].status, expected) << m;
        return st;
    }
    static ut_epoch e_;
    static ut_result r_;
    ut_solver *s_ = nullptr;
};
ut_epoch EpochAbi::e_;
ut_result EpochAbi::r_;

TEST_F(EpochAbi, StructSizeRefusedBeforeAnythingElse) {
    for (uint32_t bad : {0u, 8u, static_cast<uint32_t>(UT_EPOCH_SIZE_V1 - 1), UT_STRUCT_SIZE_MAX + 1u}) {
        e_.struct_size = bad;
        e_.num_satellites = UT_MAX_SATELLITES + 1;  // would be TOO_MANY_SATELLITES
        EXPECT_EQ(solve_all_modes_fail(UT_ERR_STRUCT_VERSION), UT_ERR_STRUCT_VERSION) << bad;
        EXPECT_EQ(r_.gps_week, e_.gps_week);
    }
}

TEST_F(EpochAbi, ResultReservedFieldsAreZero) {
    std::memset(&r_, 0x77, sizeof r_);
    ASSERT_EQ(ut_solve(s_, &e_, &r_), UT_OK);
    for (double v : r_.reserved) EXPECT_EQ(v, 0.0);
    for (const ut_solution &sol : r_.solutions) {
        for (double v : sol.reserved) EXPECT_EQ(v, 0.0);
        for (double v : sol.integrity.reserved) EXPECT_EQ(v, 0.0);
    }
    for (size_t i = 0; i < r_.num_satellites; ++i)
        for (double v : r_.sats[i].reserved) EXPECT_EQ(v, 0.0);
    for (double v : r_.street.reserved) EXPECT_EQ(v, 0.0);
    static ut_gnss_measurement_corrections mc;
    std::memset(&mc, 0x77, sizeof mc);
    ASSERT_EQ(ut_result_to_measurement_corrections(&r_, UT_MODE_PROBABILISTIC, &mc), UT_OK);
    for (double v : mc.reserved) EXPECT_EQ(v, 0.0);
    for (size_t i = 0; i < mc.num_satellites; ++i)
        for (double v : mc.sats[i].reserved) EXPECT_EQ(v, 0.0);
}

TEST_F(EpochAbi, ReservedFieldsOfTheInputMustBeZero) {
    e_.sats[3].reserved[1] = 1e-300;
    EXPECT_EQ(solve_all_modes_fail(UT_ERR_STRUCT_VERSION), UT_ERR_STRUCT_VERSION);
    e_.sats[3].reserved[1] = 0.0;
    ASSERT_EQ(ut_solve(s_, &e_, &r_), UT_OK);
    // A satellite past num_satellites is not read.
    e_.sats[UT_MAX_SATELLITES - 1].reserved[0] = 1.0;
    EXPECT_EQ(ut_solve(s_, &e_, &r_), UT_OK);
    // The override's reserved fields count only when the override is used.
    ASSERT_EQ(e_.use_street_override, 1);
    e_.street_override.reserved[0] = 2.0;
    EXPECT_EQ(solve_all_modes_fail(UT_ERR_STRUCT_VERSION), UT_ERR_STRUCT_VERSION);
}

TEST_F(EpochAbi, NewerCallerWithAZeroTailIsSolvedTheSame) {
    struct Newer {
        ut_epoch known;
        double future_field[4];
    };
    auto n = std::make_unique<Newer>();
    std::memset(n.get(), 0, sizeof *n);
    n->known = e_;
    n->known.struct_size = sizeof *n;
    static ut_result r2;
    ASSERT_EQ(ut_solve(s_, &e_, &r_), UT_OK);
    ut_solver_reset_evidence(s_);
    ASSERT_EQ(ut_solve(s_, &e_, &r_), UT_OK);
    ut_solver_reset_evidence(s_);
    ASSERT_EQ(ut_solve(s_, &n->known, &r2), UT_OK);
    EXPECT_EQ(std::memcmp(&r_, &r2, sizeof r_), 0);
    n->future_field[3] = 1.0;
    EXPECT_EQ(ut_solve(s_, &n->known, &r2), UT_ERR_STRUCT_VERSION);
}

// The generic reader, on a struct with two versions (as ut_epoch will have once a field is
// appended): a V1 caller gets the defaults for the V2 field; sizes between versions read the
// older one; a V2 caller gets all of it.
struct Toy {
    uint32_t struct_size;
    double a;
    double b_added_in_v2;
};
constexpr size_t kToyVersions[] = {offsetof(Toy, b_added_in_v2), sizeof(Toy)};

TEST(AbiReader, OlderCallerGetsDefaultsForTheRest) {
    const Toy defaults{0, -1.0, 42.0};
    Toy caller{0, 7.0, 99.0};  // b_added_in_v2 stands for bytes past an old caller's struct
    Toy out = defaults;
    caller.struct_size = static_cast<uint32_t>(kToyVersions[0]);
    ASSERT_EQ(ut::abi::read_versioned(caller, kToyVersions, 2, &out), UT_OK);
    EXPECT_EQ(out.a, 7.0);
    EXPECT_EQ(out.b_added_in_v2, 42.0);
    EXPECT_EQ(out.struct_size, sizeof(Toy));
    out = defaults;
    caller.struct_size = static_cast<uint32_t>(kToyVersions[0] + 4);  // part of b only: not read
    ASSERT_EQ(ut::abi::read_versioned(caller, kToyVersions, 2, &out), UT_OK);
    EXPECT_EQ(out.b_added_in_v2, 42.0);
    out = defaults;
    caller.struct_size = sizeof(Toy);
    ASSERT_EQ(ut::abi::read_versioned(caller, kToyVersions, 2, &out), UT_OK);
    EXPECT_EQ(out.a, 7.0);
    EXPECT_EQ(out.b_added_in_v2, 99.0);
    caller.struct_size = static_cast<uint32_t>(kToyVersions[0] - 1);
    out = defaults;
    EXPECT_EQ(ut::abi::read_versioned(caller, kToyVersions, 2, &out), UT_ERR_STRUCT_VERSION);
    EXPECT_EQ(out.a, -1.0);  // untouched on failure
}

}  // namespace
