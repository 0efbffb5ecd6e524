// Fires: t-squared growth, decay energy, point-source radiation, ignition time against the analytic value, spread.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "bsvr/hazards/Fire.h"

namespace bsvr::hazards {
namespace {

TEST(Fire, TSquaredGrowthAndCap) {
  FireDesc d;
  d.growth = FireGrowth::Medium;
  d.q_max_kw = 1000.0;
  d.start_s = 10.0;
  auto f = Fire::create(d);
  ASSERT_TRUE(f.ok()) << f.message();
  EXPECT_EQ(f->hrr(9.0), 0.0);
  EXPECT_DOUBLE_EQ(f->hrr(110.0), 0.01172 * 100.0 * 100.0);  // 117.2 kW after 100 s
  // Medium reaches 1055 kW ("1 MW") at 300 s by definition of the class: here capped at 1000 kW.
  EXPECT_NEAR(f->hrr(10.0 + std::sqrt(1000.0 / 0.01172)), 1000.0, 1e-9);
  EXPECT_DOUBLE_EQ(f->hrr(1000.0), 1000.0);
  EXPECT_DOUBLE_EQ(growthAlpha(FireGrowth::Slow), 0.00293);
  EXPECT_DOUBLE_EQ(growthAlpha(FireGrowth::Fast), 0.0469);
  EXPECT_DOUBLE_EQ(growthAlpha(FireGrowth::UltraFast), 0.1876);
  // Energy: α t³/3 during growth.
  EXPECT_NEAR(f->energyReleased(110.0), 0.01172 * 1e6 / 3.0, 1e-6);
  EXPECT_NEAR(f->massLossRate(110.0), 117.2 / 20000.0, 1e-12);
  EXPECT_NEAR(f->sootProductionRate(110.0), 0.015 * 117.2 / 20000.0, 1e-12);
  auto g = parseFireGrowth("ultra-fast");
  ASSERT_TRUE(g.ok());
  EXPECT_EQ(*g, FireGrowth::UltraFast);
  EXPECT_FALSE(parseFireGrowth("medium-rare").ok());
}

TEST(Fire, FuelControlledDecayReleasesTheFuelEnergy) {
  for (FireDecay decay : {FireDecay::Linear, FireDecay::Exponential, FireDecay::None}) {
    FireDesc d;
    d.growth = FireGrowth::Fast;
    d.q_max_kw = 500.0;
    d.decay = decay;
    d.fuel_energy_mj = 200.0;  // 200 000 kJ
    auto f = Fire::create(d);
    ASSERT_TRUE(f.ok()) << f.message();
    // Trapezoid integral of hrr(t) (dt = 0.01 s; error far below 0.1 %) equals energyReleased and, after
    // burn-out, the fuel energy (exponential: e^-20 of the rest remains at 20 time constants).
    const double tEnd = decay == FireDecay::Exponential ? f->decayStartTime() + 20.0 * 60000.0 / f->hrr(f->decayStartTime() - 1e-9)
                                                        : f->endTime() + 10.0;
    double e = 0.0;
    const double h = decay == FireDecay::Exponential ? 0.1 : 0.01;
    for (double t = 0.0; t < tEnd; t += h) e += 0.5 * h * (f->hrr(t) + f->hrr(t + h));
    EXPECT_NEAR(e, 200000.0, 200.0) << static_cast<int>(decay);
    EXPECT_NEAR(f->energyReleased(tEnd), 200000.0, 1.0);
    if (decay != FireDecay::None)
      EXPECT_NEAR(f->energyReleased(f->decayStartTime()), 0.7 * 200000.0, 1e-6);  // decay begins at 70 % consumed
    EXPECT_NEAR(f->massBurnt(tEnd), 200000.0 / 20000.0, 0.01);
  }
}

TEST(Fire, BadInputNamesTheField) {
  FireDesc d;
  d.id = "f1";
  d.q_max_kw = 0.0;
  auto r = Fire::create(d);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("q_max_kw"), std::string::npos);
  EXPECT_NE(r.message().find("f1"), std::string::npos);
  d.q_max_kw = 100.0;
  d.position.y = std::nan("");
  auto p = FireModel::create({d}, {});
  ASSERT_FALSE(p.ok());
  EXPECT_NE(p.message().find("position"), std::string::npos);
  d.position = {50.0, 1.0, 0.0};
  auto out = FireModel::create({d}, {}, Bounds3{{0, 0, 0}, {20, 10, 3}});
  ASSERT_FALSE(out.ok());
  EXPECT_NE(out.message().find("outside the map"), std::string::npos);
  EXPECT_NE(out.message().find("f1"), std::string::npos);
  d.position = {5.0, 1.0, 0.0};
  d.decay = FireDecay::Linear;  // no fuel energy, no decay_time_s
  auto dec = Fire::create(d);
  ASSERT_FALSE(dec.ok());
  EXPECT_NE(dec.message().find("decay_time_s"), std::string::npos);
  FuelItem item;
  item.id = "sofa";
  item.mass_kg = 0.0;
  auto m = FireModel::create({}, {item});
  ASSERT_FALSE(m.ok());
  EXPECT_NE(m.message().find("mass_kg"), std::string::npos);
  EXPECT_NE(m.message().find("sofa"), std::string::npos);
  item.mass_kg = 20.0;
  item.critical_flux_kw_m2 = -1.0;
  EXPECT_FALSE(FireModel::create({}, {item}).ok());
}

TEST(Fire, PointSourceFlux) {
  FireDesc d;
  d.growth = FireGrowth::UltraFast;
  d.q_max_kw = 2000.0;
  auto m = FireModel::create({d}, {});
  ASSERT_TRUE(m.ok());
  // 2 MW, χr = 0.3 at 3 m: 600/(4π·9) = 5.305 kW/m²; inverse square.
  const double q3 = m->radiantFlux({3.0, 0.0, 0.0}, 1000.0);
  EXPECT_NEAR(q3, 600.0 / (4.0 * std::numbers::pi * 9.0), 1e-12);
  EXPECT_NEAR(m->radiantFlux({0.0, 6.0, 0.0}, 1000.0), q3 / 4.0, 1e-12);
  EXPECT_EQ(m->radiantFlux({3.0, 0.0, 0.0}, -1.0), 0.0);
}

// A second item at distance R from a t² fire ignites when χr·α·t²/(4πR²) = q_crit, i.e. at
// t = sqrt(4πR²·q_crit/(χr·α)), plus its hold time; the fixed step detects it within one step after.
TEST(Fire, IgnitionTimeMatchesAnalytic) {
  for (double hold : {0.0, 2.0}) {
    FireDesc d;
    d.id = "bin";
    d.growth = FireGrowth::Fast;
    d.q_max_kw = 5000.0;
    d.start_s = 5.0;
    FuelItem sofa;
    sofa.id = "sofa";
    sofa.position = {2.0, 0.0, 0.0};
    sofa.critical_flux_kw_m2 = 10.0;
    sofa.ignition_hold_s = hold;
    sofa.mass_kg = 30.0;
    FuelItem far;
    far.id = "far";
    far.position = {40.0, 0.0, 0.0};
    far.critical_flux_kw_m2 = 20.0;
    auto m = FireModel::create({d}, {sofa, far});
    ASSERT_TRUE(m.ok()) << m.message();
    const double dt = 0.1;
    while (m->time() < 400.0) m->step(dt);
    const double R = 2.0;
    const double analytic = 5.0 + std::sqrt(4.0 * std::numbers::pi * R * R * 10.0 / (0.3 * 0.0469)) + hold;
    ASSERT_TRUE(m->ignited(0));
    EXPECT_GE(m->ignitionTime(0), analytic - 1e-9);
    EXPECT_LE(m->ignitionTime(0), analytic + dt + 1e-9);
    ASSERT_EQ(m->events().size(), 1u);  // the far item (40 m, 20 kW/m²) never ignites
    EXPECT_EQ(m->events()[0].item_id, "sofa");
    EXPECT_GE(m->events()[0].flux_kw_m2, 10.0);
    EXPECT_FALSE(m->ignited(1));
    // The sofa burns as a fire of its own: it adds to the flux, and loses mass at Q/ΔHc until burnt out.
    const int fi = m->fireOfItem(0);
    ASSERT_EQ(fi, 1);
    const Fire& f = m->fires()[static_cast<size_t>(fi)];
    const double t = m->ignitionTime(0) + 60.0;
    EXPECT_NEAR(f.hrr(t), 0.01172 * 3600.0, 1e-9);  // medium growth by default
    EXPECT_NEAR(m->remainingMass(0, t), 30.0 - f.energyReleased(t) / 20000.0, 1e-9);
    EXPECT_GT(m->burntFraction(0, t), 0.0);
    EXPECT_DOUBLE_EQ(m->burntFraction(0, f.endTime() + 1.0), 1.0);
    EXPECT_NEAR(m->remainingMass(0, f.endTime() + 1.0), 0.0, 1e-9);
  }
}

TEST(Fire, SpreadsAlongAChain) {
  // Three sofas 1.5 m apart: the fire reaches the first, whose fire then ignites the next, and so on.
  FireDesc d;
  d.growth = FireGrowth::UltraFast;
  d.q_max_kw = 1500.0;  // 450 kW radiated: 15.9 kW/m² at 1.5 m
  std::vector<FuelItem> items;
  for (int i = 0; i < 3; ++i) {
    FuelItem it;
    it.id = "item" + std::to_string(i);
    it.position = {1.5 * (i + 1), 0.0, 0.0};
    it.critical_flux_kw_m2 = 12.0;
    it.growth = FireGrowth::Fast;
    it.q_max_kw = 1500.0;
    it.mass_kg = 40.0;
    items.push_back(it);
  }
  auto m = FireModel::create({d}, items);
  ASSERT_TRUE(m.ok());
  while (m->time() < 600.0) m->step(0.1);
  ASSERT_EQ(m->events().size(), 3u);
  EXPECT_LT(m->events()[0].time_s, m->events()[1].time_s);
  EXPECT_LT(m->events()[1].time_s, m->events()[2].time_s);
  EXPECT_EQ(m->events()[2].item_id, "item2");
}

}  // namespace
}  // namespace bsvr::hazards
