#pragma once
// The 3-D scene of a lap: ground, the track surface with edge lines, kerbs and the start
// line, the reference line, the kart (chassis, seat, three wheels: the front one steered,
// the body rolled and pitched as the simulator says) and the NMPC's predicted horizon with
// its shrunk track bounds. Drawn with OpenGL 3.3 core into the current OffscreenContext.

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "models/kart_params.h"
#include "tracks/closed_curve.h"
#include "tracks/track.h"

namespace kart::render {

/// The kart's pose for drawing: position of the CoG projection on the ground [m], heights
/// and angles [m, rad] in the world frame (z up), and the front wheel's steering angle.
struct KartPose {
  double x = 0.0, y = 0.0, yaw = 0.0;
  double z = 0.25;  ///< CoG height
  double roll = 0.0, pitch = 0.0;
  double steer = 0.0;       ///< front wheel angle delta [rad], left positive
  double wheel_spin = 0.0;  ///< rolling angle of the wheels [rad] (for the tread marks)
};

/// The plan of one control step in the world: its nodes and the shrunk track bounds the
/// OCP used at them (left and right), all on the ground.
struct HorizonView {
  std::vector<Point2> nodes, left, right;
};

/// A camera: perspective (fov) or orthographic (half height of the view in metres).
struct Camera {
  Eigen::Vector3d eye = Eigen::Vector3d(-6, 0, 3);   ///< world [m]
  Eigen::Vector3d target = Eigen::Vector3d::Zero();  ///< the point looked at, world [m]
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();     ///< the screen's up, world
  double fov_y_deg = 50.0;
  bool orthographic = false;
  double ortho_half_height_m = 50.0;
};

/// RGB colours of the scene, [0, 1].
struct ScenePalette {
  Eigen::Vector3f sky{0.62f, 0.76f, 0.90f};
  Eigen::Vector3f grass{0.30f, 0.52f, 0.25f};
  Eigen::Vector3f asphalt{0.34f, 0.34f, 0.36f};
  Eigen::Vector3f edge{0.95f, 0.95f, 0.95f};
  Eigen::Vector3f kerb_red{0.80f, 0.12f, 0.10f};
  Eigen::Vector3f reference{0.95f, 0.80f, 0.15f};
  Eigen::Vector3f chassis{0.10f, 0.35f, 0.85f};
  Eigen::Vector3f seat{0.12f, 0.12f, 0.12f};
  Eigen::Vector3f tyre{0.06f, 0.06f, 0.06f};
  Eigen::Vector3f horizon{0.10f, 0.90f, 0.95f};
  Eigen::Vector3f bounds{1.00f, 0.45f, 0.05f};
};

/// The scene of one track and one kart. Builds its static meshes once; the kart and the
/// horizon move per frame. Needs a current OpenGL 3.3 context for its whole life.
class SceneRenderer {
 public:
  /// `reference`: the reference line's points (may be empty); `params`: the kart's geometry.
  SceneRenderer(const Track& track, const std::vector<Point2>& reference, const KartParams& params,
                const ScenePalette& palette = {});
  ~SceneRenderer();
  SceneRenderer(const SceneRenderer&) = delete;
  SceneRenderer& operator=(const SceneRenderer&) = delete;

  /// Clears and draws one frame of `width` x `height` pixels (the bound framebuffer's).
  void draw(const Camera& camera, const KartPose& kart, const HorizonView* horizon, int width,
            int height);

  const ScenePalette& palette() const { return palette_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  ScenePalette palette_;
};

/// The view and projection matrix of `camera` for an aspect ratio width / height.
Eigen::Matrix4f viewProjection(const Camera& camera, double aspect);

}  // namespace kart::render
