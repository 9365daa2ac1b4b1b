// The rules of paper §2.1, one by one, on concrete cells.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "services/us_obstacles/us_obstacles.hpp"
#include "test/support/params.hpp"

namespace us = naostack::us_obstacles;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kCell = 2.7 / 80;  // 33.75 mm

// config/us_obstacles.yaml (80 x 80 cells over 2.7 m, B-Human 2013's cones), but one cone along
// the robot's x axis from the robot origin, so cell (gx, 0) lies gx * 33.75 mm down the cone's
// axis.
us::Config axis_config()
{
  us::Config c = naostack::test::service_params(us::config_table(), "us_obstacles");
  c.cones[0] = {0, 0, 0, kPi / 2};
  c.centre_depth_m = c.arc_thickness_m / 2;  // the paper's plain weighted mean
  // §2.1 as written: whole arcs, every cluster, none merged (the additions have their own tests).
  c.arc_narrowing_slack = -1;
  c.min_cluster_cells = 1;
  c.merge_distance_m = 0;
  return c;
}

us::Measurement meas(std::initializer_list<float> echoes, us::Pair pair = us::Pair::LeftToLeft)
{
  us::Measurement m;
  m.pair = pair;
  for (float e : echoes) m.echoes_m[m.echo_count++] = e;
  return m;
}

void fill(us::UsGrid& g, int gx, int gy, int occupied, int free_after = 0)
{
  for (int i = 0; i < occupied; ++i) g.push(gx, gy, true);
  for (int i = 0; i < free_after; ++i) g.push(gx, gy, false);
}

us::UsGrid placed_grid(const us::Config& c = axis_config())
{
  us::UsGrid g(c);
  g.move_to({0, 0, 0});
  return g;
}

}  // namespace

TEST(UsGridRingBuffer, CellBecomesOccupiedAtTenOfSixteen)
{
  auto g = placed_grid();
  fill(g, 3, 4, 9);
  EXPECT_EQ(g.cell(3, 4).count, 9);
  EXPECT_FALSE(g.occupied(3, 4));
  g.push(3, 4, true);
  EXPECT_EQ(g.cell(3, 4).count, 10);
  EXPECT_TRUE(g.occupied(3, 4));
}

TEST(UsGridRingBuffer, KeepsOnlyTheLastSixteenMeasurements)
{
  auto g = placed_grid();
  fill(g, 0, 0, 20);
  EXPECT_EQ(g.cell(0, 0).count, 16);
  EXPECT_EQ(g.cell(0, 0).history, 0xFFFF);
  // Six free entries push six occupied ones out: 10 left, still an obstacle; the seventh ends it.
  fill(g, 0, 0, 0, 6);
  EXPECT_EQ(g.cell(0, 0).count, 10);
  EXPECT_TRUE(g.occupied(0, 0));
  g.push(0, 0, false);
  EXPECT_EQ(g.cell(0, 0).count, 9);
  EXPECT_FALSE(g.occupied(0, 0));
  // An occupied entry now drops the oldest (occupied) one: the count stays 9.
  g.push(0, 0, true);
  EXPECT_EQ(g.cell(0, 0).count, 9);
  EXPECT_EQ(g.cell(0, 0).history & 1, 1);
}

TEST(UsGridMeasurement, NormalMeasurementFreesUpToDistanceAndOccupiesArc)
{
  auto g = placed_grid();
  fill(g, 10, 0, 16);  // 0.3375 m: inside the free part of a 0.6 m measurement
  fill(g, 22, 0, 16);  // 0.7425 m: behind the arc
  fill(g, 5, 12, 16);  // 67 deg off the axis: outside the 90 deg cone
  g.add(meas({0.6f}));
  EXPECT_EQ(g.cell(10, 0).count, 15);
  EXPECT_EQ(g.cell(10, 0).history & 1, 0);
  EXPECT_EQ(g.cell(17, 0).history, 0);  // 0.574 m, free entry into an empty cell
  // Arc [0.6, 0.7): cells 18 (0.6075), 19, 20 (0.675) get an occupied entry, 21 (0.709) none.
  for (int gx : {18, 19, 20}) EXPECT_EQ(g.cell(gx, 0).count, 1) << gx;
  EXPECT_EQ(g.cell(21, 0).count, 0);
  EXPECT_EQ(g.cell(21, 0).history, 0);
  EXPECT_EQ(g.cell(22, 0).count, 16);
  EXPECT_EQ(g.cell(5, 12).count, 16);
  // The arc spans the cone: 40 deg off the axis at 0.65 m, cell (15, 13) (0.664 m, 40.9 deg).
  EXPECT_EQ(g.cell(15, 13).count, 1);
  // Ten measurements make the arc an obstacle.
  for (int i = 0; i < 9; ++i) g.add(meas({0.6f}));
  EXPECT_TRUE(g.occupied(19, 0));
  EXPECT_EQ(g.cell(19, 0).count, 10);
  EXPECT_FALSE(g.occupied(17, 0));
}

TEST(UsGridMeasurement, CloseMeasurementOnlyStrengthensExistingObstacles)
{
  auto g = placed_grid();
  fill(g, 3, 0, 12);  // 0.101 m: an obstacle already (12 of 12)
  fill(g, 4, 0, 5);   // 0.135 m: weak evidence, below the threshold
  // A full buffer whose oldest entry is free: 4 free, then 12 occupied.
  us::UsGrid h = placed_grid();
  fill(h, 2, 1, 0, 4);
  fill(h, 2, 1, 12);
  ASSERT_EQ(h.cell(2, 1).count, 12);

  const float d = 0.2f;  // <= min_distance_m 0.27: a close measurement
  g.add(meas({d}));
  h.add(meas({d}));
  EXPECT_EQ(g.cell(3, 0).count, 13);  // measured occupied again
  EXPECT_EQ(g.cell(3, 0).history & 1, 1);
  EXPECT_EQ(g.cell(4, 0).count, 5);  // untouched: not freed, not strengthened
  EXPECT_EQ(g.cell(4, 0).history, 0b11111);
  EXPECT_EQ(h.cell(2, 1).count, 13);  // the free entry that dropped out is replaced by occupied
  // The arc [0.2, 0.3) is occupied for close measurements too: cells 6 (0.2025) .. 8 (0.27).
  for (int gx : {6, 7, 8}) EXPECT_EQ(g.cell(gx, 0).count, 1) << gx;
  EXPECT_EQ(g.cell(9, 0).history, 0);

  // The same weak cell under a normal measurement at 0.5 m is freed.
  auto n = placed_grid();
  fill(n, 4, 0, 5);
  n.add(meas({0.5f}));
  EXPECT_EQ(n.cell(4, 0).history, 0b111110);
  EXPECT_EQ(n.cell(4, 0).count, 5);
}

TEST(UsGridMeasurement, DistancesAreCappedAtMaximum)
{
  auto g = placed_grid();
  fill(g, 32, 0, 16);   // 1.08 m
  fill(g, 37, 0, 16);   // 1.249 m: beyond 1.2 m
  g.add(meas({2.0f}));  // nothing within 1.2 m
  EXPECT_EQ(g.cell(32, 0).count, 15);
  EXPECT_EQ(g.cell(37, 0).count, 16);
  EXPECT_EQ(g.cell(37, 0).history & 1, 1);
  for (int gx = 0; gx < 40; ++gx) EXPECT_EQ(g.cell(gx, 0).history & 1, gx == 37 ? 1 : 0) << gx;
  // No echo at all means the same: free up to the maximum.
  g.add(meas({}));
  EXPECT_EQ(g.cell(32, 0).count, 14);
  // An echo at 1.15 m still gets its arc, up to 1.25 m.
  auto h = placed_grid();
  h.add(meas({1.15f}));
  EXPECT_EQ(h.cell(35, 0).count, 1);  // 1.181 m
  EXPECT_EQ(h.cell(36, 0).count, 1);  // 1.215 m
  EXPECT_EQ(h.cell(34, 0).count, 0);  // 1.1475 m: free
}

TEST(UsGridMeasurement, FurtherEchoesFreeUpToTheNextEcho)
{
  auto g = placed_grid();
  fill(g, 18, 0, 16);  // 0.6075 m: between the first arc [0.4, 0.5) and the second echo 0.9
  fill(g, 27, 0, 16);  // 0.911 m: at the second echo
  fill(g, 33, 0, 16);  // 1.114 m: behind the second echo
  g.add(meas({0.4f, 0.9f}));
  EXPECT_EQ(g.cell(12, 0).count, 1);    // 0.405 m: first arc
  EXPECT_EQ(g.cell(18, 0).count, 15);   // freed by the second echo
  EXPECT_EQ(g.cell(15, 0).history, 0);  // 0.506 m: free entry
  EXPECT_EQ(g.cell(27, 0).count, 16);   // its own arc is left as it was (paper, B-Human 2013)
  EXPECT_EQ(g.cell(27, 0).history, 0xFFFF);
  EXPECT_EQ(g.cell(33, 0).count, 16);  // nothing known beyond the last echo

  // A further echo beyond the maximum frees everything up to the maximum.
  auto h = placed_grid();
  fill(h, 33, 0, 16);
  h.add(meas({0.4f, 1.6f}));
  EXPECT_EQ(h.cell(33, 0).count, 15);
  // Without further echoes the area behind the arc is untouched.
  auto k = placed_grid();
  fill(k, 18, 0, 16);
  k.add(meas({0.4f}));
  EXPECT_EQ(k.cell(18, 0).count, 16);

  // Configured so, further echoes occupy their own arc as well.
  auto c = axis_config();
  c.further_echoes_occupied = true;
  auto o = placed_grid(c);
  o.add(meas({0.4f, 0.9f, 1.0f}));
  EXPECT_EQ(o.cell(27, 0).count, 1);  // 0.911 m
  EXPECT_EQ(o.cell(30, 0).count, 1);  // 1.0125 m: third arc
  EXPECT_EQ(o.cell(20, 0).history, 0);
}

TEST(UsGridMeasurement, UpToTenEchoesAndAllFourPairs)
{
  auto g = placed_grid();
  us::Measurement m = meas({0.3f, 0.4f, 0.5f, 0.6f, 0.7f, 0.8f, 0.9f, 1.0f, 1.1f, 1.15f});
  EXPECT_EQ(m.echo_count, 10);
  EXPECT_EQ(g.check(m), nullptr);
  g.add(m);
  EXPECT_EQ(g.cell(9, 0).count, 1);  // 0.304 m: first arc
  // Every pair enters its own cone: right-to-left (+2.5 deg at y = +3.75 mm) marks straight ahead.
  auto h = placed_grid();
  for (auto p : {us::Pair::RightToRight, us::Pair::LeftToRight, us::Pair::RightToLeft}) {
    h.add(meas({0.6f}, p));
  }
  // Cell (21, 0), 0.709 m ahead (about 0.66 m from each origin), is in all three cones' arcs.
  EXPECT_EQ(h.cell(21, 0).count, 3);
  // (13, -17), -54 deg from the right-to-right origin (0.66 m): inside its cone (-22.5 +- 45 deg),
  // outside the cross cones (-2.5 / +2.5 +- 45 deg).
  EXPECT_EQ(h.cell(13, -17).count, 1);
}

TEST(UsGridMeasurement, RejectsInvalidEchoes)
{
  auto g = placed_grid();
  fill(g, 10, 0, 16);
  auto bad = meas({std::numeric_limits<float>::quiet_NaN()});
  EXPECT_STREQ(g.check(bad), "echo distance is not finite");
  EXPECT_THROW(g.add(bad), std::invalid_argument);
  EXPECT_STREQ(g.check(meas({-0.1f})), "echo distance is not positive");
  EXPECT_STREQ(g.check(meas({0.0f})), "echo distance is not positive");
  EXPECT_STREQ(g.check(meas({0.8f, 0.5f})), "echo distances are not ascending");
  try {
    g.add(meas({0.8f, 0.5f}, us::Pair::RightToLeft));
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("right_to_left"), std::string::npos) << e.what();
  }
  EXPECT_EQ(g.cell(10, 0).count, 16);  // unchanged
}

TEST(UsGridForgetting, AnEmptyMeasurementEveryTwoSeconds)
{
  us::UsObstacleModel model(axis_config());
  model.set_odometry({0, 0, 0});
  auto& g = model.grid();
  fill(g, -20, 0, 16);  // behind the robot: no cone ever touches it
  const uint64_t s = 1'000'000'000ull;
  std::array<us::Measurement, 1> m{meas({2.0f})};
  model.update(10 * s, m);  // first update starts the clock
  EXPECT_EQ(g.cell(-20, 0).count, 16);
  model.update(10 * s + 1'900'000'000ull, m);
  EXPECT_EQ(g.cell(-20, 0).count, 16);
  model.update(12 * s, m);
  EXPECT_EQ(g.cell(-20, 0).count, 15);
  model.update(13 * s + 900'000'000ull, m);
  EXPECT_EQ(g.cell(-20, 0).count, 15);
  model.update(14 * s, m);
  EXPECT_EQ(g.cell(-20, 0).count, 14);
  EXPECT_EQ(model.forgets(), 2u);
  // An obstacle left behind stays an obstacle for 6 forgets (16 -> 10), i.e. 12 s, then fades.
  for (int i = 1; i <= 5; ++i) model.update((14 + 2 * i) * s, m);
  EXPECT_EQ(g.cell(-20, 0).count, 9);
  EXPECT_FALSE(g.occupied(-20, 0));
}

TEST(UsGridShift, FollowsOdometryInWholeCellsWithoutRotating)
{
  auto g = placed_grid();
  fill(g, 10, 5, 16);
  g.move_to({0.4 * kCell, 0, 0});  // less than half a cell: no shift
  EXPECT_EQ(g.cell(10, 5).count, 16);
  EXPECT_NEAR(g.robot_in_grid().x_m, 0.4 * kCell, 1e-12);
  g.move_to({3 * kCell, 0, 0});  // three cells forward: the obstacle is three cells closer
  EXPECT_EQ(g.cell(7, 5).count, 16);
  EXPECT_EQ(g.cell(10, 5).count, 0);
  EXPECT_NEAR(g.robot_in_grid().x_m, 0, 1e-12);
  // Turning does not rotate the grid: the cell stays, only its robot-relative position turns.
  g.move_to({3 * kCell, 0, kPi / 2});
  EXPECT_EQ(g.cell(7, 5).count, 16);
  EXPECT_DOUBLE_EQ(g.robot_in_grid().theta_rad, kPi / 2);
  double x = 0, y = 0;
  g.cell_center(7, 5, x, y);
  EXPECT_NEAR(x, 5 * kCell, 1e-9);
  EXPECT_NEAR(y, -7 * kCell, 1e-9);
  int gx = 0, gy = 0;
  g.cell_of(5 * kCell, -7 * kCell, gx, gy);
  EXPECT_EQ(gx, 7);
  EXPECT_EQ(gy, 5);
  g.move_to({3 * kCell, -2 * kCell, kPi / 2});  // two cells to the right in the odometry frame
  EXPECT_EQ(g.cell(7, 7).count, 16);
}

TEST(UsGridShift, CellsEnteringTheGridAreEmpty)
{
  auto g = placed_grid();
  for (int y = -40; y < 40; ++y) {
    for (int x = -40; x < 40; ++x) fill(g, x, y, 16);
  }
  g.move_to({kCell, -2 * kCell, 0});
  for (int y = -40; y < 40; ++y) {
    for (int x = -40; x < 40; ++x) {
      const bool entered = x == 39 || y <= -39;
      ASSERT_EQ(g.cell(x, y).count, entered ? 0 : 16) << x << "," << y;
    }
  }
  EXPECT_EQ(g.cluster().size(), 1u);  // one cluster of 79 x 78 cells
  EXPECT_EQ(g.cluster()[0].cells, 79 * 78);
  g.move_to({-100 * kCell, 0, 0});  // a jump beyond the grid: nothing is kept
  for (int y = -40; y < 40; ++y) {
    for (int x = -40; x < 40; ++x) ASSERT_EQ(g.cell(x, y).count, 0);
  }
  EXPECT_EQ(g.cluster().size(), 0u);
  fill(g, 1, 1, 10);  // the occupied-cell bookkeeping survived the shifts
  EXPECT_EQ(g.cluster().size(), 1u);
}

TEST(UsGridCluster, CentreIsWeightedByOccupiedCounts)
{
  auto g = placed_grid();
  fill(g, 20, 0, 16);
  fill(g, 21, 0, 10);
  fill(g, 22, 1, 12);   // diagonal neighbour: same cluster
  fill(g, 23, 0, 9);    // below the threshold: neither a member nor a bridge
  fill(g, 20, 10, 12);  // a second cluster
  auto obs = g.cluster();
  ASSERT_EQ(obs.size(), 2u);
  const auto& a = obs[0].cells == 3 ? obs[0] : obs[1];
  const auto& b = obs[0].cells == 3 ? obs[1] : obs[0];
  EXPECT_EQ(a.cells, 3);
  EXPECT_EQ(a.weight, 38);
  // Polar mean weighted by counts (robot at the grid origin).
  const double d22 = std::hypot(22.0, 1.0) * kCell, a22 = std::atan2(1.0, 22.0);
  const double d = (16 * 20 * kCell + 10 * 21 * kCell + 12 * d22) / 38;
  const double dir = (12 * a22) / 38;
  EXPECT_NEAR(a.x_m, d * std::cos(dir), 1e-9);
  EXPECT_NEAR(a.y_m, d * std::sin(dir), 1e-9);
  EXPECT_EQ(b.cells, 1);
  EXPECT_NEAR(b.x_m, 20 * kCell, 1e-9);
  EXPECT_NEAR(b.y_m, 10 * kCell, 1e-9);
  // A single cell's covariance is its own extent: cell^2 / 12 on both axes.
  EXPECT_NEAR(b.cov_xx, kCell * kCell / 12, 1e-12);
  EXPECT_NEAR(b.cov_yy, kCell * kCell / 12, 1e-12);
  EXPECT_NEAR(b.cov_xy, 0, 1e-12);
}

TEST(UsGridCluster, CovarianceFollowsTheSpreadOfTheCells)
{
  auto g = placed_grid();
  fill(g, 20, 0, 16);
  fill(g, 21, 0, 16);  // two cells along x: radial spread only
  auto obs = g.cluster();
  ASSERT_EQ(obs.size(), 1u);
  const double var_r = 0.25 * kCell * kCell + kCell * kCell / 12;
  EXPECT_NEAR(obs[0].cov_xx, var_r, 1e-12);
  EXPECT_NEAR(obs[0].cov_yy, kCell * kCell / 12, 1e-12);
  EXPECT_NEAR(obs[0].cov_xy, 0, 1e-12);
  // Two cells side by side at 45 deg: the larger variance lies across the direction.
  auto h = placed_grid();
  fill(h, 20, 20, 16);
  fill(h, 19, 21, 16);
  auto o = h.cluster();
  ASSERT_EQ(o.size(), 1u);
  EXPECT_LT(o[0].cov_xy, 0);  // spread along (-1, 1)
  EXPECT_NEAR(o[0].cov_xx, o[0].cov_yy, 1e-4);
}

TEST(UsGridCluster, CovarianceOfAWideArcCoversItsEnds)
{
  // A single cone's echo: an arc over the whole 90 deg cone at 0.9 m. The obstacle may be at
  // either end; the reported Gaussian must not put those ends beyond 2.5 standard deviations.
  auto g = placed_grid();
  const double d = 0.9;
  for (int k = -45; k <= 45; ++k) {
    int gx = 0, gy = 0;
    g.cell_of(d * std::cos(k * kPi / 180), d * std::sin(k * kPi / 180), gx, gy);
    if (g.cell(gx, gy).count == 0) fill(g, gx, gy, 16);
  }
  const auto obs = g.cluster();
  ASSERT_EQ(obs.size(), 1u);
  const auto& o = obs[0];
  auto mahalanobis = [&](double x, double y) {
    const double dx = x - o.x_m, dy = y - o.y_m, det = o.cov_xx * o.cov_yy - o.cov_xy * o.cov_xy;
    return std::sqrt((o.cov_yy * dx * dx - 2 * o.cov_xy * dx * dy + o.cov_xx * dy * dy) / det);
  };
  for (double a : {-40.0, -20.0, 0.0, 20.0, 40.0}) {
    EXPECT_LT(mahalanobis(d * std::cos(a * kPi / 180), d * std::sin(a * kPi / 180)), 2.5) << a << " deg";
  }
  // Still tight across a narrow cluster's range: two cells along x keep their radial variance
  // (CovarianceFollowsTheSpreadOfTheCells).
}

TEST(UsGridCluster, RobotRelativeWhenTurnedAndClustersBehindStayConnected)
{
  auto g = placed_grid();
  g.move_to({0, 0, kPi / 2});
  fill(g, 0, 20, 16);  // in front of a robot facing +y
  auto obs = g.cluster();
  ASSERT_EQ(obs.size(), 1u);
  EXPECT_NEAR(obs[0].x_m, 20 * kCell, 1e-9);
  EXPECT_NEAR(obs[0].y_m, 0, 1e-9);
  // A cluster straight behind the robot spans +-pi: its centre is behind, not in front.
  auto h = placed_grid();
  fill(h, -20, 1, 16);
  fill(h, -20, 0, 16);
  fill(h, -20, -1, 16);
  auto b = h.cluster();
  ASSERT_EQ(b.size(), 1u);
  EXPECT_LT(b[0].x_m, -0.6);
  EXPECT_NEAR(b[0].y_m, 0, 1e-6);
}

TEST(UsGridCluster, CentreMovedBackToTheObstacleRadius)
{
  auto c = axis_config();
  c.centre_depth_m = 0.15;  // 0.1 m behind the arc's middle
  auto g = placed_grid(c);
  fill(g, 20, 0, 16);
  auto obs = g.cluster();
  ASSERT_EQ(obs.size(), 1u);
  EXPECT_NEAR(obs[0].x_m, 20 * kCell + 0.1, 1e-9);
  EXPECT_NEAR(obs[0].y_m, 0, 1e-12);
}

TEST(UsGridCluster, MinimumClusterSize)
{
  auto c = axis_config();
  c.min_cluster_cells = 2;
  auto g = placed_grid(c);
  fill(g, 20, 0, 16);
  EXPECT_EQ(g.cluster().size(), 0u);
  fill(g, 20, 1, 16);
  EXPECT_EQ(g.cluster().size(), 1u);
}

TEST(UsObstacleModel, ClearedAndFrozenWhilePenalized)
{
  us::UsObstacleModel model(axis_config());
  model.set_odometry({0, 0, 0});
  std::array<us::Measurement, 1> m{meas({0.6f})};
  for (int i = 0; i < 10; ++i) model.update(static_cast<uint64_t>(i) * 100'000'000ull, m);
  ASSERT_EQ(model.obstacles().size(), 1u);
  model.set_penalized(true);
  EXPECT_EQ(model.grid().cell(19, 0).count, 0);
  EXPECT_EQ(model.obstacles().size(), 0u);
  EXPECT_EQ(model.update(1'100'000'000ull, m).size(), 0u);
  EXPECT_EQ(model.grid().cell(19, 0).count, 0);  // nothing entered while penalized
  model.set_penalized(false);
  model.update(1'200'000'000ull, m);
  EXPECT_EQ(model.grid().cell(19, 0).count, 1);
}

TEST(UsObstacleModel, InvalidMeasurementIsReportedAndTheOtherEntered)
{
  us::UsObstacleModel model(axis_config());
  model.set_odometry({0, 0, 0});
  std::array<us::Measurement, 2> m{meas({std::numeric_limits<float>::infinity()}),
                                   meas({0.6f}, us::Pair::RightToRight)};
  std::string errors;
  model.update(0, m, &errors);
  EXPECT_EQ(model.invalid(), 1u);
  EXPECT_EQ(errors, "left_to_left: echo distance is not finite\n");
  // The right-to-right cone (-22.5 deg) still marked its arc: (20, -5), 0.638 m from its origin.
  EXPECT_EQ(model.grid().cell(20, -5).count, 1);
}

TEST(UsConfig, ValidateNamesTheField)
{
  us::Config c = naostack::test::service_params(us::config_table(), "us_obstacles");
  EXPECT_NO_THROW(c.validate());
  c.occupied_threshold = 17;
  try {
    c.validate();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("occupied_threshold"), std::string::npos);
  }
  c.occupied_threshold = 10;
  c.cones[1].opening_rad = 0;
  try {
    c.validate();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("right_to_right"), std::string::npos);
  }
}

TEST(UsSnapshot, RowMajorRobotAtTheCentre)
{
  auto g = placed_grid();
  fill(g, 3, -2, 11);
  std::vector<uint8_t> snap(6400, 99);
  g.snapshot(snap.data(), snap.size());
  EXPECT_EQ(snap[static_cast<size_t>(-2 + 40) * 80 + (3 + 40)], 11);
  size_t nonzero = 0;
  for (auto v : snap) nonzero += v != 0;
  EXPECT_EQ(nonzero, 1u);
  EXPECT_THROW(g.snapshot(snap.data(), 100), std::invalid_argument);
}

// ---- additions to §2.1 for the NAO V6's sonar (issue 22) ----------------------------------------

TEST(UsPosture, TiltAndExpectedFloorFollowTheTorsoAngles)
{
  const us::Config c = axis_config();
  EXPECT_NEAR(us::torso_tilt_rad(0, 0), 0.0, 1e-9);
  EXPECT_NEAR(us::torso_tilt_rad(0.3, 0), 0.3, 1e-9);
  EXPECT_NEAR(us::torso_tilt_rad(0, -0.4), 0.4, 1e-9);
  EXPECT_NEAR(us::torso_tilt_rad(0.3, 0.4), std::acos(std::cos(0.3) * std::cos(0.4)), 1e-9);
  us::Posture p;
  // Upright: sonar height over the sine of the depression (config: 0.377 m, 17 deg: 1.289 m).
  EXPECT_NEAR(us::expected_floor_m(c, 0, p), c.floor_sonar_height_m / std::sin(c.floor_depression_rad), 1e-9);
  EXPECT_NEAR(us::expected_floor_m(c, 0, p), 1.289, 0.002);
  // Pitched 3 deg forward: the straight-ahead floor is 3 deg steeper; a cone to the side less so.
  p.angle_y_rad = 3 * kPi / 180;
  EXPECT_NEAR(us::expected_floor_m(c, 0, p), c.floor_sonar_height_m / std::sin(c.floor_depression_rad + p.angle_y_rad),
              1e-6);
  EXPECT_LT(us::expected_floor_m(c, 0, p), us::expected_floor_m(c, 22.5 * kPi / 180, p));
  // Rolled to the right (LoLA angle X > 0): the right cone's floor comes nearer, the left's recedes.
  us::Posture r;
  r.angle_x_rad = 0.05;
  EXPECT_LT(us::expected_floor_m(c, -kPi / 8, r), us::expected_floor_m(c, 0, r));
  EXPECT_GT(us::expected_floor_m(c, kPi / 8, r), us::expected_floor_m(c, 0, r));
  // Leaning back by more than the depression: no floor.
  us::Posture back;
  back.angle_y_rad = -0.4;
  EXPECT_TRUE(std::isinf(us::expected_floor_m(c, 0, back)));
  // Bad IMU values: taken as upright.
  us::Posture nan;
  nan.angle_y_rad = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NEAR(us::expected_floor_m(c, 0, nan), us::expected_floor_m(c, 0, us::Posture{}), 1e-12);
}

TEST(UsObstacleModel, NothingIsEnteredWhileTheTorsoIsTiltedBeyondTheLimit)
{
  us::UsObstacleModel model(axis_config());
  model.set_odometry({0, 0, 0});
  const std::array<us::Measurement, 1> m{meas({0.6f})};
  us::Posture fallen;
  fallen.angle_y_rad = model.grid().config().max_tilt_rad + 0.01;  // just beyond the limit, forward
  model.set_posture(fallen);
  for (int i = 0; i < 12; ++i) model.update(static_cast<uint64_t>(i) * 96'000'000ull, m);
  EXPECT_EQ(model.tilted(), 12u);
  EXPECT_EQ(model.grid().cell(19, 0).history, 0);  // the arc's cell: not a single entry
  EXPECT_EQ(model.grid().cell(10, 0).history, 0);  // nor the free part
  EXPECT_TRUE(model.obstacles().empty());
  // Sideways (roll) counts as well; within the limit the same measurement is entered.
  us::Posture side;
  side.angle_x_rad = -(model.grid().config().max_tilt_rad + 0.01);
  model.set_posture(side);
  model.update(12 * 96'000'000ull, m);
  EXPECT_EQ(model.tilted(), 13u);
  us::Posture walking;
  walking.angle_y_rad = model.grid().config().max_tilt_rad - 0.01;
  walking.angle_x_rad = 0.0;
  model.set_posture(walking);
  for (int i = 0; i < 10; ++i) model.update((13 + static_cast<uint64_t>(i)) * 96'000'000ull, m);
  EXPECT_EQ(model.tilted(), 13u);
  EXPECT_TRUE(model.grid().occupied(19, 0));
  ASSERT_EQ(model.obstacles().size(), 1u);
  // Torso angles that are not numbers (a bad IMU frame) leave the posture unknown: the
  // measurement is entered as before the limit existed, nothing is counted as tilted.
  us::Posture bad;
  bad.angle_x_rad = std::numeric_limits<double>::quiet_NaN();
  bad.angle_y_rad = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(std::isnan(us::torso_tilt_rad(bad.angle_x_rad, bad.angle_y_rad)));
  model.set_posture(bad);
  const uint16_t before = model.grid().cell(19, 0).history;
  model.update(23 * 96'000'000ull, m);
  EXPECT_EQ(model.tilted(), 13u);
  EXPECT_EQ(model.grid().cell(19, 0).history, static_cast<uint16_t>(((before << 1) | 1u) & 0xFFFF));
}

TEST(UsObstacleModel, FloorEchoesAreEnteredAsFreeUpToTheExpectedFloor)
{
  us::Config c = axis_config();
  us::UsObstacleModel model(c);
  model.set_odometry({0, 0, 0});
  us::Posture lean;
  lean.angle_y_rad = 0.07;  // 4 deg forward: floor straight ahead at ~1.07 m
  const double floor = us::expected_floor_m(c, 0, lean);
  ASSERT_GT(floor, 1.0);
  ASSERT_LT(floor, 1.12);
  model.set_posture(lean);
  const float echo = static_cast<float>(floor - 0.02);  // the floor, within the margin
  const std::array<us::Measurement, 1> m{meas({echo})};
  for (int i = 0; i < 12; ++i) model.update(static_cast<uint64_t>(i) * 96'000'000ull, m);
  EXPECT_EQ(model.floor_echoes(), 12u);
  EXPECT_TRUE(model.obstacles().empty());
  int gx = 0, gy = 0;
  model.grid().cell_of(echo + 0.03, 0, gx, gy);
  EXPECT_EQ(model.grid().cell(gx, gy).count, 0);  // no arc at the echo
  model.grid().cell_of(0.8, 0, gx, gy);
  EXPECT_EQ(model.grid().cell(gx, gy).history, 0);  // nothing but free entries before the floor
  model.grid().cell_of(floor - c.floor_margin_m - 0.03, 0, gx, gy);
  EXPECT_EQ(model.grid().cell(gx, gy).history, 0);
  // Upright, the same distance is nearer than the floor: an obstacle.
  us::UsObstacleModel upright(c);
  upright.set_odometry({0, 0, 0});
  for (int i = 0; i < 12; ++i) upright.update(static_cast<uint64_t>(i) * 96'000'000ull, m);
  EXPECT_EQ(upright.floor_echoes(), 0u);
  EXPECT_EQ(upright.obstacles().size(), 1u);
}

TEST(UsObstacleModel, NearEchoesAreTheOwnArmWhileAnArmIsInFront)
{
  us::Config c = axis_config();
  const std::array<us::Measurement, 1> arm{meas({0.25f})}, far{meas({0.6f})};
  us::Posture front;
  front.shoulder_pitch_rad = {0.3, 1.5};  // left arm held in front
  front.shoulder_roll_rad = {0.05, -0.15};
  EXPECT_TRUE(us::arm_in_front(c, front, 0));
  EXPECT_FALSE(us::arm_in_front(c, front, 1));
  us::Posture wide = front;
  wide.shoulder_roll_rad = {1.2, -0.15};  // held out sideways
  EXPECT_FALSE(us::arm_in_front(c, wide, 0));

  us::UsObstacleModel model(c);
  model.set_odometry({0, 0, 0});
  model.grid().push(5, 0, true);  // something in the arm's range: a close measurement would touch it
  model.set_posture(front);
  for (int i = 0; i < 12; ++i) model.update(static_cast<uint64_t>(i) * 96'000'000ull, arm);
  EXPECT_EQ(model.arm_echoes(), 12u);
  EXPECT_EQ(model.grid().cell(5, 0).history, 1);  // untouched: neither freed nor strengthened
  EXPECT_EQ(model.grid().cell(8, 0).history, 0);
  // Beyond echo_within_m the echo is an obstacle, arm or not.
  for (int i = 0; i < 10; ++i) model.update((12 + static_cast<uint64_t>(i)) * 96'000'000ull, far);
  EXPECT_EQ(model.arm_echoes(), 12u);
  EXPECT_TRUE(model.grid().occupied(19, 0));
  // Arms down: the near echo is a measurement (free up to it, arc at it).
  us::UsObstacleModel down(c);
  down.set_odometry({0, 0, 0});
  down.update(0, arm);
  EXPECT_EQ(down.arm_echoes(), 0u);
  EXPECT_EQ(down.grid().cell(8, 0).count, 1);  // 0.27 m: inside the arc [0.25, 0.35)
}

TEST(UsGridNarrowing, AnArcMarksOnlyCellsNearItsBestSupportedOnes)
{
  us::Config c = axis_config();
  c.arc_narrowing_slack = 2;
  auto g = placed_grid(c);
  // An obstacle already seen 40 deg left at 0.65 m (cell (15, 13)): 8 occupied entries.
  fill(g, 15, 13, 8);
  g.add(meas({0.6f}));
  // The arc [0.6, 0.7) crosses it: only cells with at least 8 - 2 entries get one more.
  EXPECT_EQ(g.cell(15, 13).count, 9);
  EXPECT_EQ(g.cell(19, 0).count, 0);  // on the arc, straight ahead: left alone ...
  EXPECT_EQ(g.cell(19, 0).history, 0);
  EXPECT_EQ(g.cell(10, 0).history, 0);  // ... the free part is still free: (10, 0) got a free entry
  EXPECT_EQ(g.cell(10, 0).count, 0);
  // A fresh arc (nothing marked on it yet) marks all of it, as §2.1.
  auto h = placed_grid(c);
  h.add(meas({0.6f}));
  EXPECT_EQ(h.cell(19, 0).count, 1);
  EXPECT_EQ(h.cell(15, 13).count, 1);
  // Slack -1: the whole arc whatever is on it.
  c.arc_narrowing_slack = -1;
  auto p = placed_grid(c);
  fill(p, 15, 13, 8);
  p.add(meas({0.6f}));
  EXPECT_EQ(p.cell(19, 0).count, 1);
}

TEST(UsGridCluster, ClustersNearerThanTheMergeDistanceAreOneObstacle)
{
  us::Config c = axis_config();
  c.merge_distance_m = 0.3;
  auto g = placed_grid(c);
  fill(g, 20, 0, 16);    // (0.675, 0)
  fill(g, 20, 5, 12);    // (0.675, 0.169): 0.169 m apart, not neighbours
  fill(g, 20, -20, 10);  // (0.675, -0.675): far from both
  const auto obs = g.cluster();
  ASSERT_EQ(obs.size(), 2u);
  const us::Obstacle& merged = obs[0].cells == 2 ? obs[0] : obs[1];
  ASSERT_EQ(merged.cells, 2);
  EXPECT_EQ(merged.weight, 28);
  EXPECT_NEAR(merged.y_m, 12.0 / 28 * 5 * kCell, 0.01);       // weighted by the counts
  EXPECT_GT(merged.cov_yy, (5 * kCell) * (5 * kCell) * 0.2);  // the spread of both
  c.merge_distance_m = 0;
  auto h = placed_grid(c);
  fill(h, 20, 0, 16);
  fill(h, 20, 5, 12);
  EXPECT_EQ(h.cluster().size(), 2u);
}
