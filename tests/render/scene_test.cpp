// The renderer where the answer is known: a circular track, the kart on it seen from
// behind. The image centre is the kart (the driver's red suit), the bottom centre the
// asphalt under the camera, the top row the sky; the top view shows the whole circle. PNG
// output decodes to the same pixels.

#include "render/scene.h"

#include <gtest/gtest.h>
#include <stb_image.h>

#include <cmath>
#include <filesystem>

#include "render/frame_output.h"
#include "render/offscreen_context.h"
#include "tests/test_util/temporary_path.h"

namespace kart::render {
namespace {

/// A circle of radius 30 m, 3 m either side.
Track circleTrack() {
  std::vector<TrackPoint> points;
  for (int i = 0; i < 120; ++i) {
    const double a = 2.0 * M_PI * i / 120.0;
    points.push_back({30.0 * std::cos(a), 30.0 * std::sin(a), 3.0, 3.0});
  }
  return Track("circle", points);
}

struct Pixel {
  int r, g, b;
};

Pixel at(const std::vector<std::uint8_t>& rgb, int width, int x, int y) {
  const std::size_t i = (static_cast<std::size_t>(y) * width + x) * 3;
  return {rgb[i], rgb[i + 1], rgb[i + 2]};
}

class SceneTest : public ::testing::Test {
 protected:
  static constexpr int kWidth = 96, kHeight = 64;
  SceneTest() : context(kWidth, kHeight, 4), scene(circleTrack(), {}, params) {}

  /// The kart at (30, 0) heading north (counter-clockwise round the circle).
  KartPose kart() const {
    KartPose pose;
    pose.x = 30.0;
    pose.y = 0.0;
    pose.yaw = M_PI / 2;
    pose.z = params.chassis.cog_height_m;
    return pose;
  }

  std::vector<std::uint8_t> render(const Camera& camera) {
    context.bind();
    scene.draw(camera, kart(), nullptr, kWidth, kHeight);
    std::vector<std::uint8_t> rgb;
    context.readRgb(rgb);
    return rgb;
  }

  KartParams params;
  OffscreenContext context;
  SceneRenderer scene;
};

TEST_F(SceneTest, ChaseViewHasTheKartAtTheCentreTheTrackBelowAndTheSkyAbove) {
  Camera camera;
  // Behind and above the kart, looking at the driver's torso (0.3 m above the CoG).
  camera.target = Eigen::Vector3d(30.0, -0.05, 0.55);
  camera.eye = Eigen::Vector3d(30.0, -4.0, 1.2);
  camera.fov_y_deg = 40.0;
  const std::vector<std::uint8_t> rgb = render(camera);
  ASSERT_EQ(rgb.size(), static_cast<std::size_t>(kWidth * kHeight * 3));

  // The centre: the driver's red suit (0.85, 0.2, 0.15) under at least the ambient light.
  const Pixel centre = at(rgb, kWidth, kWidth / 2, kHeight / 2);
  EXPECT_GT(centre.r, 100) << centre.r << " " << centre.g << " " << centre.b;
  EXPECT_LT(centre.g, 80);
  EXPECT_LT(centre.b, 80);

  // The bottom centre: the asphalt just ahead of the camera, grey (equal channels).
  const Pixel road = at(rgb, kWidth, kWidth / 2, kHeight - 2);
  const ScenePalette palette;
  const int grey = static_cast<int>(palette.asphalt.x() * 255);
  EXPECT_NEAR(road.r, road.g, 6) << road.r << " " << road.g << " " << road.b;
  EXPECT_NEAR(road.g, road.b, 8);
  EXPECT_GT(road.r, grey * 0.5);
  EXPECT_LT(road.r, grey * 1.05);

  // The top row: nothing but sky (the clear colour).
  for (int x = 0; x < kWidth; x += 8) {
    const Pixel sky = at(rgb, kWidth, x, 0);
    EXPECT_NEAR(sky.r, palette.sky.x() * 255, 2);
    EXPECT_NEAR(sky.g, palette.sky.y() * 255, 2);
    EXPECT_NEAR(sky.b, palette.sky.z() * 255, 2);
  }
}

TEST_F(SceneTest, TopViewSeesGrassInTheMiddleAndTrackOnTheCircle) {
  Camera camera;
  camera.orthographic = true;
  camera.target = Eigen::Vector3d::Zero();
  camera.eye = Eigen::Vector3d(0, 0, 100);
  camera.up = Eigen::Vector3d::UnitY();
  camera.ortho_half_height_m = 32.0;  // 1 px = 1 m
  const std::vector<std::uint8_t> rgb = render(camera);
  const Pixel middle = at(rgb, kWidth, kWidth / 2, kHeight / 2);
  EXPECT_GT(middle.g, middle.r + 20) << "grass at the circle's centre";
  // The track on the circle's left, at (-30, 0): grey. The image x of -30 m is 48 - 30.
  const Pixel road = at(rgb, kWidth, kWidth / 2 - 30, kHeight / 2);
  EXPECT_NEAR(road.r, road.g, 8) << road.r << " " << road.g << " " << road.b;
  EXPECT_NEAR(road.g, road.b, 10);
}

TEST_F(SceneTest, PngOfAFrameDecodesToTheSamePixels) {
  Camera camera;
  camera.eye = Eigen::Vector3d(30.0, -6.0, 2.0);
  camera.target = Eigen::Vector3d(30.0, 0.0, 0.3);
  const std::vector<std::uint8_t> rgb = render(camera);
  const std::string path = test::temporaryPath("scene_test.png");
  writePng(path, kWidth, kHeight, rgb);
  int width = 0, height = 0, channels = 0;
  unsigned char* decoded = stbi_load(path.c_str(), &width, &height, &channels, 3);
  ASSERT_NE(decoded, nullptr) << stbi_failure_reason();
  EXPECT_EQ(width, kWidth);
  EXPECT_EQ(height, kHeight);
  EXPECT_TRUE(std::equal(rgb.begin(), rgb.end(), decoded));
  stbi_image_free(decoded);
  std::filesystem::remove(path);
}

TEST(OffscreenContext, RefusesImpossibleSizes) {
  EXPECT_THROW(OffscreenContext(0, 10), std::invalid_argument);
  EXPECT_THROW(OffscreenContext(10, 10, 0), std::invalid_argument);
}

}  // namespace
}  // namespace kart::render
