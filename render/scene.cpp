#include "render/scene.h"

#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "render/mesh.h"

namespace kart::render {

namespace {

const char* const kVertexShader = R"(#version 330 core
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
layout(location = 2) in vec3 colour;
uniform mat4 view_projection;
uniform mat4 model;
out vec3 v_normal;
out vec3 v_colour;
out vec3 v_world;
void main() {
  vec4 world = model * vec4(position, 1.0);
  v_world = world.xyz;
  v_normal = mat3(model) * normal;
  v_colour = colour;
  gl_Position = view_projection * world;
}
)";

// Lambert light from a high sun plus ambient; a faint 5 m grid on the ground so that speed
// reads on the screen; distance fog into the sky colour (off for the top view).
const char* const kFragmentShader = R"(#version 330 core
in vec3 v_normal;
in vec3 v_colour;
in vec3 v_world;
uniform vec3 sun;
uniform vec3 sky;
uniform vec3 eye;
uniform float grid_spacing;
uniform float fog_distance;
out vec4 fragment;
void main() {
  vec3 n = normalize(v_normal);
  vec3 c = v_colour * (0.55 + 0.45 * max(dot(n, sun), 0.0));
  if (grid_spacing > 0.0) {
    vec2 cell = v_world.xy / grid_spacing;
    vec2 distance_to_line = abs(fract(cell - 0.5) - 0.5) / max(fwidth(cell), vec2(1e-6));
    float line = 1.0 - min(min(distance_to_line.x, distance_to_line.y), 1.0);
    c = mix(c, c * 0.82, line);
  }
  if (fog_distance > 0.0) {
    float f = clamp((length(v_world - eye) - 0.3 * fog_distance) / fog_distance, 0.0, 0.7);
    c = mix(c, sky, f);
  }
  fragment = vec4(c, 1.0);
}
)";

GLuint compile(GLenum kind, const char* source) {
  const GLuint shader = glCreateShader(kind);
  glShaderSource(shader, 1, &source, nullptr);
  glCompileShader(shader);
  GLint ok = GL_FALSE;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (ok != GL_TRUE) {
    char log[1024] = {};
    glGetShaderInfoLog(shader, sizeof log, nullptr, log);
    glDeleteShader(shader);
    throw std::runtime_error(std::string("render: shader does not compile: ") + log);
  }
  return shader;
}

/// A mesh on the GPU: one vertex array and buffer, drawn as triangles.
class GpuMesh {
 public:
  GpuMesh() {
    glGenVertexArrays(1, &array_);
    glGenBuffers(1, &buffer_);
    glBindVertexArray(array_);
    glBindBuffer(GL_ARRAY_BUFFER, buffer_);
    const auto stride = static_cast<GLsizei>(sizeof(Vertex));
    // GL takes offsets into the bound buffer as pointers.
    const std::size_t offsets[3] = {offsetof(Vertex, position), offsetof(Vertex, normal),
                                    offsetof(Vertex, colour)};
    for (GLuint i = 0; i < 3; ++i) {
      glVertexAttribPointer(
          i, 3, GL_FLOAT, GL_FALSE, stride,
          reinterpret_cast<const void*>(offsets[i]));  // NOLINT(performance-no-int-to-ptr)
      glEnableVertexAttribArray(i);
    }
    glBindVertexArray(0);
  }
  ~GpuMesh() {
    glDeleteBuffers(1, &buffer_);
    glDeleteVertexArrays(1, &array_);
  }
  GpuMesh(const GpuMesh&) = delete;
  GpuMesh& operator=(const GpuMesh&) = delete;

  void upload(const MeshData& data, bool dynamic) {
    glBindBuffer(GL_ARRAY_BUFFER, buffer_);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(data.vertices.size() * sizeof(Vertex)),
                 data.vertices.data(), dynamic ? GL_STREAM_DRAW : GL_STATIC_DRAW);
    count_ = static_cast<GLsizei>(data.vertices.size());
  }
  void draw() const {
    if (count_ == 0) return;
    glBindVertexArray(array_);
    glDrawArrays(GL_TRIANGLES, 0, count_);
  }

 private:
  GLuint array_ = 0, buffer_ = 0;
  GLsizei count_ = 0;
};

Eigen::Vector3f toFloat(const Eigen::Vector3d& v) { return v.cast<float>(); }

/// Samples of a closed curve every `step` metres (at least 16).
std::vector<Point2> sampled(const ClosedCurve& curve, double step) {
  const int n = std::max(16, static_cast<int>(std::ceil(curve.length() / step)));
  std::vector<Point2> points(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) points[i] = curve.position(curve.length() * i / n);
  return points;
}

}  // namespace

Eigen::Matrix4f viewProjection(const Camera& camera, double aspect) {
  const Eigen::Vector3d f = (camera.target - camera.eye).normalized();
  Eigen::Vector3d up = camera.up.normalized();
  if (std::abs(f.dot(up)) > 0.999) up = Eigen::Vector3d::UnitY();  // looking straight down
  const Eigen::Vector3d s = f.cross(up).normalized();
  const Eigen::Vector3d u = s.cross(f);
  Eigen::Matrix4d view = Eigen::Matrix4d::Identity();
  view.block<1, 3>(0, 0) = s.transpose();
  view.block<1, 3>(1, 0) = u.transpose();
  view.block<1, 3>(2, 0) = -f.transpose();
  view(0, 3) = -s.dot(camera.eye);
  view(1, 3) = -u.dot(camera.eye);
  view(2, 3) = f.dot(camera.eye);
  const double distance = (camera.target - camera.eye).norm();
  const double near_plane = 0.1;
  const double far_plane = camera.orthographic ? distance + 100.0 : 2000.0;
  Eigen::Matrix4d projection = Eigen::Matrix4d::Zero();
  if (camera.orthographic) {
    const double top = camera.ortho_half_height_m, right = top * aspect;
    projection(0, 0) = 1.0 / right;
    projection(1, 1) = 1.0 / top;
    projection(2, 2) = -2.0 / (far_plane - near_plane);
    projection(2, 3) = -(far_plane + near_plane) / (far_plane - near_plane);
    projection(3, 3) = 1.0;
  } else {
    const double t = 1.0 / std::tan(0.5 * camera.fov_y_deg * M_PI / 180.0);
    projection(0, 0) = t / aspect;
    projection(1, 1) = t;
    projection(2, 2) = -(far_plane + near_plane) / (far_plane - near_plane);
    projection(2, 3) = -2.0 * far_plane * near_plane / (far_plane - near_plane);
    projection(3, 2) = -1.0;
  }
  return (projection * view).cast<float>();
}

struct SceneRenderer::Impl {
  GLuint program = 0;
  GLint view_projection = -1, model = -1, sun = -1, sky = -1, eye = -1, grid = -1, fog = -1;
  GpuMesh ground, track, body, front_wheel, rear_wheel, horizon;
  MeshData horizon_data;
  KartParams params;
  double track_extent_m = 100.0;

  void setModel(const Eigen::Affine3f& pose) const {
    glUniformMatrix4fv(model, 1, GL_FALSE, pose.matrix().data());
  }
};

SceneRenderer::SceneRenderer(const Track& track, const std::vector<Point2>& reference,
                             const KartParams& params, const ScenePalette& palette)
    : impl_(std::make_unique<Impl>()), palette_(palette) {
  Impl& m = *impl_;
  m.params = params;
  const GLuint vertex = compile(GL_VERTEX_SHADER, kVertexShader);
  const GLuint fragment = compile(GL_FRAGMENT_SHADER, kFragmentShader);
  m.program = glCreateProgram();
  glAttachShader(m.program, vertex);
  glAttachShader(m.program, fragment);
  glLinkProgram(m.program);
  glDeleteShader(vertex);
  glDeleteShader(fragment);
  GLint linked = GL_FALSE;
  glGetProgramiv(m.program, GL_LINK_STATUS, &linked);
  if (linked != GL_TRUE) throw std::runtime_error("render: the shader program does not link");
  m.view_projection = glGetUniformLocation(m.program, "view_projection");
  m.model = glGetUniformLocation(m.program, "model");
  m.sun = glGetUniformLocation(m.program, "sun");
  m.sky = glGetUniformLocation(m.program, "sky");
  m.eye = glGetUniformLocation(m.program, "eye");
  m.grid = glGetUniformLocation(m.program, "grid_spacing");
  m.fog = glGetUniformLocation(m.program, "fog_distance");

  // The ground: a square around the track's bounding box.
  const ClosedCurve& centre = track.centreLine();
  const std::vector<Point2> centre_points = sampled(centre, 0.25);
  double min_x = 1e300, max_x = -1e300, min_y = 1e300, max_y = -1e300;
  for (const Point2& p : centre_points) {
    min_x = std::min(min_x, p.x), max_x = std::max(max_x, p.x);
    min_y = std::min(min_y, p.y), max_y = std::max(max_y, p.y);
  }
  m.track_extent_m = std::max(max_x - min_x, max_y - min_y);
  const float margin = 400.0f;
  MeshData ground;
  const auto gx0 = static_cast<float>(min_x) - margin, gx1 = static_cast<float>(max_x) + margin;
  const auto gy0 = static_cast<float>(min_y) - margin, gy1 = static_cast<float>(max_y) + margin;
  ground.quad({gx0, gy0, 0}, {gx1, gy0, 0}, {gx1, gy1, 0}, {gx0, gy1, 0}, Eigen::Vector3f::UnitZ(),
              palette.grass);
  m.ground.upload(ground, false);

  // The track: surface, white edge lines, kerbs in the corners, the start line, the
  // reference line. Layers a few millimetres apart so that depth never mixes them.
  MeshData t;
  const std::size_t n = centre_points.size();
  const double step = centre.length() / static_cast<double>(n);
  std::vector<Point2> left(n), right(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double s = step * static_cast<double>(i);
    const CurveSample c = centre.evaluate(s);
    const double nx = -std::sin(c.heading), ny = std::cos(c.heading);
    left[i] = {c.x + track.widthLeft(s) * nx, c.y + track.widthLeft(s) * ny};
    right[i] = {c.x - track.widthRight(s) * nx, c.y - track.widthRight(s) * ny};
  }
  const Eigen::Vector3f up = Eigen::Vector3f::UnitZ();
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t j = (i + 1) % n;
    const auto at = [](const Point2& p, float z) {
      return Eigen::Vector3f(static_cast<float>(p.x), static_cast<float>(p.y), z);
    };
    t.quad(at(right[i], 0.004f), at(right[j], 0.004f), at(left[j], 0.004f), at(left[i], 0.004f), up,
           palette.asphalt);
  }
  t.ribbon(left, -0.12, 0.0, 0.008, palette.edge, true);
  t.ribbon(right, 0.0, 0.12, 0.008, palette.edge, true);
  // Kerbs outside the edges where the track turns tighter than a 25 m radius: 1 m blocks,
  // red and white.
  for (std::size_t i = 0; i < n; ++i) {
    const double s = step * static_cast<double>(i);
    if (std::abs(centre.curvature(s)) < 1.0 / 25.0) continue;
    const bool red = static_cast<long>(std::floor(s)) % 2 == 0;
    const Eigen::Vector3f colour = red ? palette.kerb_red : palette.edge;
    const std::size_t j = (i + 1) % n;
    t.ribbon({left[i], left[j]}, 0.0, 0.35, 0.006, colour, false);
    t.ribbon({right[i], right[j]}, -0.35, 0.0, 0.006, colour, false);
  }
  // The start line: a chequered band across the track at s = 0.
  {
    const CurveSample c = centre.evaluate(0.0);
    const Eigen::Vector2d along(std::cos(c.heading), std::sin(c.heading));
    const Eigen::Vector2d across(-along.y(), along.x());
    const double cell = 0.25;
    const double wl = track.widthLeft(0.0), wr = track.widthRight(0.0);
    const int cells = static_cast<int>(std::ceil((wl + wr) / cell));
    for (int row = 0; row < 2; ++row) {
      for (int k = 0; k < cells; ++k) {
        const Eigen::Vector3f colour =
            (k + row) % 2 == 0 ? palette.edge : Eigen::Vector3f(0.05f, 0.05f, 0.05f);
        const double a0 = -wr + k * cell, a1 = std::min(wl, a0 + cell);
        const double b0 = (row - 1) * cell, b1 = b0 + cell;
        const auto p = [&](double a, double b) {
          const Eigen::Vector2d q = Eigen::Vector2d(c.x, c.y) + a * across + b * along;
          return Eigen::Vector3f(static_cast<float>(q.x()), static_cast<float>(q.y()), 0.01f);
        };
        t.quad(p(a0, b0), p(a0, b1), p(a1, b1), p(a1, b0), up, colour);
      }
    }
  }
  if (reference.size() >= 2) t.ribbon(reference, -0.04, 0.04, 0.012, palette.reference, true);
  m.track.upload(t, false);

  // The kart in its body frame (x forward from the CoG, z up from the CoG): a low chassis
  // and floor tray, side pods, nose, seat, the driver's torso and helmet. Wheels apart.
  const ChassisParams& g = params.chassis;
  const float h = static_cast<float>(g.cog_height_m);
  const float front = static_cast<float>(g.footprint_front_m);
  const float rear = static_cast<float>(g.footprint_rear_m);
  const float half_width = static_cast<float>(g.half_width_m);
  const auto at = [](float x, float y, float z) {
    return Eigen::Affine3f(Eigen::Translation3f(x, y, z));
  };
  MeshData body;
  const float floor_z = 0.05f - h;  // 5 cm of ground clearance
  body.box(at(0.5f * (front - rear) - 0.05f, 0, floor_z + 0.02f),
           {0.5f * (front + rear) - 0.1f, 0.30f, 0.02f}, palette.chassis);
  body.box(at(front - 0.12f, 0, floor_z + 0.08f), {0.12f, 0.42f, 0.07f}, palette.chassis);  // nose
  for (const float side : {-1.0f, 1.0f}) {
    body.box(at(-0.05f, side * (half_width - 0.2f), floor_z + 0.07f), {0.28f, 0.08f, 0.06f},
             palette.chassis);  // side pods
  }
  body.box(at(-rear + 0.06f, 0, floor_z + 0.1f), {0.06f, half_width - 0.05f, 0.06f},
           palette.seat);                                                      // rear bumper
  body.box(at(-0.12f, 0, floor_z + 0.2f), {0.2f, 0.2f, 0.16f}, palette.seat);  // seat
  body.box(at(-0.05f, 0, floor_z + 0.5f), {0.13f, 0.19f, 0.22f},
           Eigen::Vector3f(0.85f, 0.2f, 0.15f));  // driver
  body.sphere(at(-0.02f, 0, floor_z + 0.86f), 0.13f,
              Eigen::Vector3f(0.95f, 0.95f, 0.2f));                              // helmet
  body.box(at(0.30f, 0, floor_z + 0.42f), {0.02f, 0.16f, 0.02f}, palette.seat);  // steering wheel
  m.body.upload(body, false);
  MeshData front_wheel, rear_wheel;
  front_wheel.cylinder(Eigen::Affine3f::Identity(),
                       static_cast<float>(params.wheels.radius_front_m), 0.07f, palette.tyre);
  rear_wheel.cylinder(Eigen::Affine3f::Identity(), static_cast<float>(params.wheels.radius_rear_m),
                      0.10f, palette.tyre);
  m.front_wheel.upload(front_wheel, false);
  m.rear_wheel.upload(rear_wheel, false);
}

SceneRenderer::~SceneRenderer() { glDeleteProgram(impl_->program); }

void SceneRenderer::draw(const Camera& camera, const KartPose& kart, const HorizonView* horizon,
                         int width, int height) {
  Impl& m = *impl_;
  glClearColor(palette_.sky.x(), palette_.sky.y(), palette_.sky.z(), 1.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glEnable(GL_DEPTH_TEST);
  glDisable(GL_CULL_FACE);
  glUseProgram(m.program);
  const Eigen::Matrix4f vp = viewProjection(camera, static_cast<double>(width) / height);
  glUniformMatrix4fv(m.view_projection, 1, GL_FALSE, vp.data());
  const Eigen::Vector3f sun = Eigen::Vector3f(0.3f, 0.4f, 0.85f).normalized();
  glUniform3fv(m.sun, 1, sun.data());
  glUniform3fv(m.sky, 1, palette_.sky.data());
  const Eigen::Vector3f eye = toFloat(camera.eye);
  glUniform3fv(m.eye, 1, eye.data());
  glUniform1f(m.fog, camera.orthographic ? 0.0f : static_cast<float>(m.track_extent_m * 1.5));

  m.setModel(Eigen::Affine3f::Identity());
  glUniform1f(m.grid, 5.0f);
  m.ground.draw();
  glUniform1f(m.grid, 0.0f);
  m.track.draw();

  // The plan and its bounds, wider in the top view so that they stay visible.
  if (horizon != nullptr && horizon->nodes.size() >= 2) {
    const double scale =
        camera.orthographic ? std::max(1.0, camera.ortho_half_height_m / 15.0) : 1.0;
    m.horizon_data.clear();
    m.horizon_data.ribbon(horizon->left, -0.03 * scale, 0.03 * scale, 0.02, palette_.bounds, false);
    m.horizon_data.ribbon(horizon->right, -0.03 * scale, 0.03 * scale, 0.02, palette_.bounds,
                          false);
    m.horizon_data.ribbon(horizon->nodes, -0.06 * scale, 0.06 * scale, 0.03, palette_.horizon,
                          false);
    for (const Point2& p : horizon->nodes) {
      const auto x = static_cast<float>(p.x), y = static_cast<float>(p.y);
      const auto r = static_cast<float>(0.09 * scale);
      m.horizon_data.quad({x - r, y - r, 0.035f}, {x + r, y - r, 0.035f}, {x + r, y + r, 0.035f},
                          {x - r, y + r, 0.035f}, Eigen::Vector3f::UnitZ(), palette_.horizon);
    }
    m.horizon.upload(m.horizon_data, true);
    m.setModel(Eigen::Affine3f::Identity());
    m.horizon.draw();
  }

  // The body rolls and pitches about the CoG; the wheels stay on the ground.
  const auto yaw = static_cast<float>(kart.yaw);
  const Eigen::Affine3f ground_frame =
      Eigen::Translation3f(static_cast<float>(kart.x), static_cast<float>(kart.y), 0.0f) *
      Eigen::AngleAxisf(yaw, Eigen::Vector3f::UnitZ());
  const Eigen::Affine3f body_frame =
      Eigen::Translation3f(static_cast<float>(kart.x), static_cast<float>(kart.y),
                           static_cast<float>(kart.z)) *
      Eigen::AngleAxisf(yaw, Eigen::Vector3f::UnitZ()) *
      Eigen::AngleAxisf(static_cast<float>(kart.pitch), Eigen::Vector3f::UnitY()) *
      Eigen::AngleAxisf(static_cast<float>(kart.roll), Eigen::Vector3f::UnitX());
  m.setModel(body_frame);
  m.body.draw();
  const ChassisParams& g = m.params.chassis;
  const auto spin = static_cast<float>(kart.wheel_spin);
  const auto rf = static_cast<float>(m.params.wheels.radius_front_m);
  const auto rr = static_cast<float>(m.params.wheels.radius_rear_m);
  m.setModel(ground_frame * Eigen::Translation3f(static_cast<float>(g.cog_to_front_m), 0.0f, rf) *
             Eigen::AngleAxisf(static_cast<float>(kart.steer), Eigen::Vector3f::UnitZ()) *
             Eigen::AngleAxisf(spin, Eigen::Vector3f::UnitY()));
  m.front_wheel.draw();
  for (const double side : {-1.0, 1.0}) {
    m.setModel(ground_frame *
               Eigen::Translation3f(-static_cast<float>(g.cog_to_rear_m),
                                    static_cast<float>(side * g.half_track_rear_m), rr) *
               Eigen::AngleAxisf(spin, Eigen::Vector3f::UnitY()));
    m.rear_wheel.draw();
  }
  glBindVertexArray(0);
}

}  // namespace kart::render
