// The only translation unit of nextview_sim that includes EGL and GLES headers.
#include "common/sim/renderer.hpp"

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GLES3/gl3.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <map>
#include <mutex>
#include <vector>

#include "common/sim/imaging.hpp"
#include "common/sim/mesh.hpp"
#include "common/sim/rng.hpp"

namespace nextview::sim {
namespace {

constexpr const char* kDriverHint =
    "install the EGL driver: apt-get install libegl1 libegl-mesa0 libgl1-mesa-dri libgbm1 "
    "(Mesa: llvmpipe on a CPU), or the GPU vendor's EGL driver";

constexpr const char* kVertexShader = R"(#version 300 es
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec2 a_uv;
uniform mat4 u_clip_from_object;
uniform mat4 u_camera_from_object;
uniform mat3 u_world_from_object;
out vec2 v_uv;
out vec3 v_normal_world;
out float v_depth_m;
void main() {
  v_uv = a_uv;
  v_normal_world = u_world_from_object * a_normal;
  v_depth_m = (u_camera_from_object * vec4(a_position, 1.0)).z;
  gl_Position = u_clip_from_object * vec4(a_position, 1.0);
}
)";

constexpr const char* kFragmentShader = R"(#version 300 es
precision highp float;
precision highp int;
uniform sampler2D u_texture;
uniform vec3 u_light_world;
uniform float u_ambient;
uniform float u_noise_sigma;
uniform uint u_seed;
uniform uint u_instance;
in vec2 v_uv;
in vec3 v_normal_world;
in float v_depth_m;
layout(location = 0) out vec4 o_colour;
layout(location = 1) out vec4 o_instance;  // the 4 bytes of a uint32, little-endian
layout(location = 2) out vec4 o_depth;     // the 4 bytes of a float32
vec4 Bytes(uint v) {  // UNORM8 stores k / 255 exactly as k
  return vec4(float(v & 255u), float((v >> 8) & 255u), float((v >> 16) & 255u), float(v >> 24)) / 255.0;
}
uint Hash(uint x) {  // integer hash: the same bits on every driver
  x ^= x >> 16; x *= 0x7feb352du; x ^= x >> 15; x *= 0x846ca68bu; x ^= x >> 16;
  return x;
}
vec2 Gaussian2(uint h) {
  float u1 = (float(Hash(h) >> 8) + 1.0) / 16777217.0;
  float u2 = float(Hash(h ^ 0x9e3779b9u) >> 8) / 16777216.0;
  float r = sqrt(-2.0 * log(u1));
  return r * vec2(cos(6.2831853 * u2), sin(6.2831853 * u2));
}
void main() {
  vec3 albedo = texture(u_texture, v_uv).rgb;
  float diffuse = max(dot(normalize(v_normal_world), u_light_world), 0.0);
  vec3 colour = albedo * (u_ambient + (1.0 - u_ambient) * diffuse);
  if (u_noise_sigma > 0.0) {
    uvec2 p = uvec2(gl_FragCoord.xy);
    uint h = Hash(p.x + Hash(p.y + u_seed));
    colour += (u_noise_sigma / 255.0) * vec3(Gaussian2(h), Gaussian2(h + 0x6a09e667u).x);
  }
  o_colour = vec4(colour, 1.0);
  o_instance = Bytes(u_instance);
  o_depth = Bytes(floatBitsToUint(v_depth_m));
}
)";

/// EGL displays are per process; initialise once, terminate with the last renderer.
std::mutex g_display_mutex;
std::map<EGLDisplay, int> g_display_users;

template <class F>
F Proc(const char* name) {
  return reinterpret_cast<F>(eglGetProcAddress(name));
}

bool HasExtension(const char* list, const char* name) {
  if (!list) return false;
  const std::size_t n = std::strlen(name);
  for (const char* p = list; (p = std::strstr(p, name)) != nullptr; p += n)
    if ((p == list || p[-1] == ' ') && (p[n] == ' ' || p[n] == '\0')) return true;
  return false;
}

std::string EglErrorText() {
  char text[32];
  std::snprintf(text, sizeof text, "EGL error 0x%04x", static_cast<unsigned>(eglGetError()));
  return text;
}

struct Candidate {
  EGLDisplay display;
  std::string platform;
};

/// Initialised displays to try, best first: GPUs through EGL_EXT_platform_device (unless
/// `platform` is surfaceless), then Mesa's surfaceless display (unless it is device).
std::vector<Candidate> CandidateDisplays(const std::string& platform) {
  const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  if (!client)
    throw RendererError("EGL has no client extensions (EGL 1.5 / glvnd libEGL missing?): " + std::string(kDriverHint));
  const auto get_display = Proc<PFNEGLGETPLATFORMDISPLAYEXTPROC>("eglGetPlatformDisplayEXT");
  if (!get_display) throw RendererError("eglGetPlatformDisplayEXT is missing: " + std::string(kDriverHint));
  std::vector<Candidate> candidates;
  if (platform != "surfaceless" && HasExtension(client, "EGL_EXT_platform_device")) {
    const auto query_devices = Proc<PFNEGLQUERYDEVICESEXTPROC>("eglQueryDevicesEXT");
    const auto query_device_string = Proc<PFNEGLQUERYDEVICESTRINGEXTPROC>("eglQueryDeviceStringEXT");
    EGLDeviceEXT devices[16];
    EGLint count = 0;
    if (query_devices && query_device_string && query_devices(16, devices, &count)) {
      for (EGLint i = 0; i < count; ++i) {
        // Mesa lists its software rasteriser as a device too; a GPU is what we look for here.
        if (HasExtension(query_device_string(devices[i], EGL_EXTENSIONS), "EGL_MESA_device_software")) continue;
        EGLDisplay display = get_display(EGL_PLATFORM_DEVICE_EXT, devices[i], nullptr);
        if (display != EGL_NO_DISPLAY && eglInitialize(display, nullptr, nullptr))
          candidates.push_back({display, "device"});
      }
    }
    if (platform == "device" && candidates.empty())
      throw RendererError("no GPU found through EGL_EXT_platform_device (renderer.platform: device)");
  }
  if (platform != "device") {
    if (!HasExtension(client, "EGL_MESA_platform_surfaceless")) {
      if (candidates.empty())
        throw RendererError("EGL_MESA_platform_surfaceless is not offered: " + std::string(kDriverHint));
    } else {
      EGLDisplay display = get_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
      if (display != EGL_NO_DISPLAY && eglInitialize(display, nullptr, nullptr))
        candidates.push_back({display, "surfaceless"});
      else if (candidates.empty())
        throw RendererError("cannot open the surfaceless EGL display (" + EglErrorText() + "): " + kDriverHint);
    }
  }
  return candidates;
}

/// An OpenGL ES 3 context on `display`, made current. @throws RendererError.
EGLContext CreateContext(EGLDisplay display) {
  if (!eglBindAPI(EGL_OPENGL_ES_API))
    throw RendererError("EGL cannot bind OpenGL ES (" + EglErrorText() + "): install libgles2");
  const EGLint config_attributes[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_ES3_BIT, EGL_SURFACE_TYPE, EGL_PBUFFER_BIT,
                                      EGL_NONE};
  EGLConfig egl_config = nullptr;
  EGLint count = 0;
  if (!eglChooseConfig(display, config_attributes, &egl_config, 1, &count) || count < 1) {
    const EGLint any_surface[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_ES3_BIT, EGL_SURFACE_TYPE, 0, EGL_NONE};
    if (!eglChooseConfig(display, any_surface, &egl_config, 1, &count) || count < 1)
      throw RendererError("no EGL config for OpenGL ES 3 (" + EglErrorText() + "): " + kDriverHint);
  }
  const EGLint context_attributes[] = {EGL_CONTEXT_MAJOR_VERSION, 3, EGL_CONTEXT_MINOR_VERSION, 0, EGL_NONE};
  EGLContext context = eglCreateContext(display, egl_config, EGL_NO_CONTEXT, context_attributes);
  if (context == EGL_NO_CONTEXT)
    throw RendererError("cannot create an OpenGL ES 3 context (" + EglErrorText() + "): " + kDriverHint);
  // Surfaceless contexts need EGL_KHR_surfaceless_context (Mesa and the vendor drivers have it).
  if (!eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, context)) {
    const std::string error = EglErrorText();
    eglDestroyContext(display, context);
    throw RendererError("cannot make an OpenGL ES 3 context current without a surface (" + error + "): " + kDriverHint);
  }
  return context;
}

GLuint Compile(GLenum type, const char* source) {
  const GLuint shader = glCreateShader(type);
  glShaderSource(shader, 1, &source, nullptr);
  glCompileShader(shader);
  GLint ok = 0;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[2048];
    glGetShaderInfoLog(shader, sizeof log, nullptr, log);
    throw RendererError(std::string("shader does not compile: ") + log);
  }
  return shader;
}

struct GpuMesh {
  GLuint vao{0}, vbo{0}, ibo{0}, texture{0};
  GLsizei index_count{0};
};

GLuint UploadTexture(const ImageU8& image, bool repeat) {
  GLuint texture = 0;
  glGenTextures(1, &texture);
  glBindTexture(GL_TEXTURE_2D, texture);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB8, image.width, image.height, 0, GL_RGB, GL_UNSIGNED_BYTE, image.data.data());
  glGenerateMipmap(GL_TEXTURE_2D);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  const GLint wrap = repeat ? GL_REPEAT : GL_CLAMP_TO_EDGE;
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, wrap);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, wrap);
  return texture;
}

void UploadMesh(GpuMesh& m, const Mesh& mesh, GLenum usage) {
  if (!m.vao) {
    glGenVertexArrays(1, &m.vao);
    glGenBuffers(1, &m.vbo);
    glGenBuffers(1, &m.ibo);
  }
  glBindVertexArray(m.vao);
  glBindBuffer(GL_ARRAY_BUFFER, m.vbo);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(mesh.vertices.size() * sizeof(float)), mesh.vertices.data(),
               usage);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, m.ibo);
  glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(mesh.indices.size() * sizeof(std::uint32_t)),
               mesh.indices.data(), usage);
  const GLsizei stride = Mesh::kFloatsPerVertex * sizeof(float);
  for (GLuint a = 0; a < 3; ++a) glEnableVertexAttribArray(a);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride, nullptr);
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<const void*>(3 * sizeof(float)));
  glVertexAttribPointer(2, 2, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<const void*>(6 * sizeof(float)));
  glBindVertexArray(0);
  m.index_count = static_cast<GLsizei>(mesh.indices.size());
}

Mesh Quad(const Eigen::Vector3f corners[4], const Eigen::Vector2f uv[4], const Eigen::Vector3f& normal) {
  Mesh mesh;
  for (int k = 0; k < 4; ++k) {
    const float v[Mesh::kFloatsPerVertex] = {corners[k].x(), corners[k].y(), corners[k].z(), normal.x(),
                                             normal.y(),     normal.z(),     uv[k].x(),      uv[k].y()};
    mesh.vertices.insert(mesh.vertices.end(), v, v + Mesh::kFloatsPerVertex);
  }
  mesh.indices = {0, 1, 2, 0, 2, 3};  // counter-clockwise about `normal` (callers order corners so)
  return mesh;
}

}  // namespace

struct Renderer::Impl {
  const ObjectDatabase* db{nullptr};
  RendererConfig config;
  EGLDisplay display{EGL_NO_DISPLAY};
  EGLContext context{EGL_NO_CONTEXT};
  std::string platform;
  GLuint program{0};
  GLint u_clip_from_object{-1}, u_camera_from_object{-1}, u_world_from_object{-1}, u_light_world{-1}, u_ambient{-1},
      u_noise_sigma{-1}, u_seed{-1}, u_instance{-1}, u_texture{-1};
  // Ground truth goes to RGBA8 attachments holding raw 32-bit words: RGBA8 read-back is the
  // fast path of every driver (integer and float formats are far slower on llvmpipe).
  GLuint fbo{0}, colour_rb{0}, instance_rb{0}, depth_value_rb{0}, depth_rb{0};
  int fbo_width{0}, fbo_height{0};
  std::map<ClassId, GpuMesh> meshes;
  GpuMesh table, background;
  ImageU8 table_image;
  double table_size_x{-1}, table_size_y{-1};
  std::vector<std::uint8_t> rgba;

  void MakeCurrent() {
    if (eglGetCurrentContext() != context && !eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, context))
      throw RendererError("eglMakeCurrent failed (" + EglErrorText() + ")");
  }

  void EnsureFramebuffer(int width, int height) {
    if (fbo && width == fbo_width && height == fbo_height) return;
    if (!fbo) {
      glGenFramebuffers(1, &fbo);
      glGenRenderbuffers(1, &colour_rb);
      glGenRenderbuffers(1, &instance_rb);
      glGenRenderbuffers(1, &depth_value_rb);
      glGenRenderbuffers(1, &depth_rb);
    }
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    const GLuint colour_buffers[3] = {colour_rb, instance_rb, depth_value_rb};
    for (GLenum i = 0; i < 3; ++i) {
      glBindRenderbuffer(GL_RENDERBUFFER, colour_buffers[i]);
      glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, width, height);
      glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0 + i, GL_RENDERBUFFER, colour_buffers[i]);
    }
    glBindRenderbuffer(GL_RENDERBUFFER, depth_rb);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT32F, width, height);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth_rb);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
      throw RendererError("the off-screen framebuffer is incomplete on " +
                          std::string(reinterpret_cast<const char*>(glGetString(GL_RENDERER))));
    fbo_width = width;
    fbo_height = height;
  }

  const GpuMesh& ClassMesh(ClassId id) {
    auto it = meshes.find(id);
    if (it != meshes.end()) return it->second;
    const ObjectClass* c = db->Find(id);
    if (!c) std::abort();  // @pre: scene classes come from this database
    GpuMesh m;
    UploadMesh(m, BuildMesh(*c), GL_STATIC_DRAW);
    m.texture = UploadTexture(db->LoadTexture(*c), false);
    return meshes.emplace(id, m).first->second;
  }

  void EnsureTable(double sx, double sy) {
    if (!table.texture) table.texture = UploadTexture(table_image, true);
    if (sx == table_size_x && sy == table_size_y) return;
    const float hx = static_cast<float>(sx / 2), hy = static_cast<float>(sy / 2);
    const float su = static_cast<float>(config.table_texture_px_per_m / table_image.width);
    const float sv = static_cast<float>(config.table_texture_px_per_m / table_image.height);
    const Eigen::Vector3f corners[4] = {{-hx, -hy, 0}, {hx, -hy, 0}, {hx, hy, 0}, {-hx, hy, 0}};
    Eigen::Vector2f uv[4];
    for (int k = 0; k < 4; ++k) uv[k] = {corners[k].x() * su, corners[k].y() * sv};
    UploadMesh(table, Quad(corners, uv, Eigen::Vector3f::UnitZ()), GL_DYNAMIC_DRAW);
    table_size_x = sx;
    table_size_y = sy;
  }

  void Draw(const GpuMesh& m, const Eigen::Matrix4d& P, const Eigen::Isometry3d& X_camera_object,
            const Eigen::Matrix3d& R_world_object, std::uint32_t instance) {
    const Eigen::Matrix4f clip = (P * X_camera_object.matrix()).cast<float>();
    const Eigen::Matrix4f camera = X_camera_object.matrix().cast<float>();
    const Eigen::Matrix3f normal = R_world_object.cast<float>();
    glUniformMatrix4fv(u_clip_from_object, 1, GL_FALSE, clip.data());
    glUniformMatrix4fv(u_camera_from_object, 1, GL_FALSE, camera.data());
    glUniformMatrix3fv(u_world_from_object, 1, GL_FALSE, normal.data());
    glUniform1ui(u_instance, instance);
    glBindTexture(GL_TEXTURE_2D, m.texture);
    glBindVertexArray(m.vao);
    glDrawElements(GL_TRIANGLES, m.index_count, GL_UNSIGNED_INT, nullptr);
  }
};

Renderer::Renderer(const ObjectDatabase& db, const RendererConfig& config) : impl_(std::make_unique<Impl>()) {
  Impl& r = *impl_;
  r.db = &db;
  r.config = config;
  // The first candidate that gives a working context wins (a GPU whose driver cannot do
  // ES 3 falls back to llvmpipe under platform: auto).
  std::string errors;
  // Held from eglInitialize until this renderer counts as a user of its display: otherwise the
  // last other renderer's destructor can terminate the display in between (another episode's
  // camera, in one process: "no EGL config (EGL_NOT_INITIALIZED)").
  std::unique_lock display_lock(g_display_mutex);
  for (const Candidate& candidate : CandidateDisplays(config.platform)) {
    try {
      r.context = CreateContext(candidate.display);
      r.display = candidate.display;
      r.platform = candidate.platform;
      break;
    } catch (const RendererError& e) {
      errors += (errors.empty() ? "" : "; ") + candidate.platform + ": " + e.what();
    }
  }
  if (r.context == EGL_NO_CONTEXT)
    throw RendererError(errors.empty() ? std::string("no EGL display: ") + kDriverHint : errors);
  ++g_display_users[r.display];
  display_lock.unlock();

  const GLuint vs = Compile(GL_VERTEX_SHADER, kVertexShader), fs = Compile(GL_FRAGMENT_SHADER, kFragmentShader);
  r.program = glCreateProgram();
  glAttachShader(r.program, vs);
  glAttachShader(r.program, fs);
  glLinkProgram(r.program);
  glDeleteShader(vs);
  glDeleteShader(fs);
  GLint ok = 0;
  glGetProgramiv(r.program, GL_LINK_STATUS, &ok);
  if (!ok) throw RendererError("shader program does not link");
  r.u_clip_from_object = glGetUniformLocation(r.program, "u_clip_from_object");
  r.u_camera_from_object = glGetUniformLocation(r.program, "u_camera_from_object");
  r.u_world_from_object = glGetUniformLocation(r.program, "u_world_from_object");
  r.u_light_world = glGetUniformLocation(r.program, "u_light_world");
  r.u_ambient = glGetUniformLocation(r.program, "u_ambient");
  r.u_noise_sigma = glGetUniformLocation(r.program, "u_noise_sigma");
  r.u_seed = glGetUniformLocation(r.program, "u_seed");
  r.u_instance = glGetUniformLocation(r.program, "u_instance");
  r.u_texture = glGetUniformLocation(r.program, "u_texture");

  r.table_image = detail::DrawTableTexture(config.table_seed, 512, 512);
  // Background: a quad on the far plane in clip space, a 1x1 grey texture, full ambient.
  const std::uint8_t grey = static_cast<std::uint8_t>(config.background_grey);
  ImageU8 pixel(1, 1, 3, grey);
  const Eigen::Vector3f corners[4] = {{-1, -1, 0.9999f}, {-1, 1, 0.9999f}, {1, 1, 0.9999f}, {1, -1, 0.9999f}};
  const Eigen::Vector2f uv[4] = {{0.5f, 0.5f}, {0.5f, 0.5f}, {0.5f, 0.5f}, {0.5f, 0.5f}};
  UploadMesh(r.background, Quad(corners, uv, Eigen::Vector3f::UnitZ()), GL_STATIC_DRAW);
  r.background.texture = UploadTexture(pixel, false);
}

Renderer::~Renderer() {
  Impl& r = *impl_;
  if (r.display == EGL_NO_DISPLAY) return;
  if (r.context != EGL_NO_CONTEXT) {
    eglMakeCurrent(r.display, EGL_NO_SURFACE, EGL_NO_SURFACE, r.context);
    for (auto& [id, m] : r.meshes) {
      glDeleteTextures(1, &m.texture);
      glDeleteBuffers(1, &m.vbo);
      glDeleteBuffers(1, &m.ibo);
      glDeleteVertexArrays(1, &m.vao);
    }
    eglMakeCurrent(r.display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    eglDestroyContext(r.display, r.context);
  }
  const std::lock_guard lock(g_display_mutex);
  if (--g_display_users[r.display] == 0) {
    eglTerminate(r.display);
    g_display_users.erase(r.display);
  }
}

std::string Renderer::DeviceName() const {
  impl_->MakeCurrent();
  const auto* name = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  return std::string(name ? name : "?") + " (EGL platform " + impl_->platform + ")";
}

RenderedView Renderer::Render(const Scene& scene, const Eigen::Isometry3d& X_world_camera,
                              const StereoCameraConfig& camera, std::uint64_t noise_seed, bool ground_truth) {
  Impl& r = *impl_;
  r.MakeCurrent();
  const CameraIntrinsics k = camera.Intrinsics();
  r.EnsureFramebuffer(k.width, k.height);
  r.EnsureTable(scene.table_size_x_m, scene.table_size_y_m);
  glBindFramebuffer(GL_FRAMEBUFFER, r.fbo);
  const GLenum buffers[3] = {GL_COLOR_ATTACHMENT0, static_cast<GLenum>(ground_truth ? GL_COLOR_ATTACHMENT1 : GL_NONE),
                             static_cast<GLenum>(ground_truth ? GL_COLOR_ATTACHMENT2 : GL_NONE)};
  glDrawBuffers(3, buffers);
  glDisable(GL_DITHER);  // ground truth words must be stored exactly
  glDisable(GL_BLEND);
  glViewport(0, 0, k.width, k.height);
  const GLfloat one = 1.0f;
  const GLfloat zeros[4] = {0, 0, 0, 0};
  glClearBufferfv(GL_DEPTH, 0, &one);
  if (ground_truth) {
    glClearBufferfv(GL_COLOR, 1, zeros);
    glClearBufferfv(GL_COLOR, 2, zeros);
  }
  glUseProgram(r.program);
  glUniform1i(r.u_texture, 0);
  glActiveTexture(GL_TEXTURE0);
  glUniform1f(r.u_noise_sigma, static_cast<float>(camera.noise_sigma));
  glUniform1ui(r.u_seed, static_cast<GLuint>(Mix64(noise_seed) & 0xFFFFFFFFu));
  const Eigen::Vector3f light(
      static_cast<float>(std::cos(camera.light_elevation_rad) * std::cos(camera.light_azimuth_rad)),
      static_cast<float>(std::cos(camera.light_elevation_rad) * std::sin(camera.light_azimuth_rad)),
      static_cast<float>(std::sin(camera.light_elevation_rad)));
  glUniform3f(r.u_light_world, light.x(), light.y(), light.z());

  // Background first, without depth writes, with full ambient light and zero depth/id.
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_CULL_FACE);
  glUniform1f(r.u_ambient, 1.0f);
  const Eigen::Matrix4d zero = Eigen::Matrix4d::Zero();
  const Eigen::Matrix4f identity = Eigen::Matrix4f::Identity();
  const Eigen::Matrix3f identity3 = Eigen::Matrix3f::Identity();
  glUniformMatrix4fv(r.u_clip_from_object, 1, GL_FALSE, identity.data());
  const Eigen::Matrix4f zero_f = zero.cast<float>();
  glUniformMatrix4fv(r.u_camera_from_object, 1, GL_FALSE, zero_f.data());
  glUniformMatrix3fv(r.u_world_from_object, 1, GL_FALSE, identity3.data());
  glUniform1ui(r.u_instance, kNoInstance);
  glBindTexture(GL_TEXTURE_2D, r.background.texture);
  glBindVertexArray(r.background.vao);
  glDrawElements(GL_TRIANGLES, r.background.index_count, GL_UNSIGNED_INT, nullptr);

  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glEnable(GL_CULL_FACE);
  glCullFace(GL_BACK);
  glFrontFace(GL_CW);  // the projection keeps image rows top-down, which mirrors the winding
  glUniform1f(r.u_ambient, static_cast<float>(camera.ambient));
  const Eigen::Matrix4d P = ProjectionFromIntrinsics(k, camera.near_m, camera.far_m);
  const Eigen::Isometry3d X_camera_world = X_world_camera.inverse();
  r.Draw(r.table, P, X_camera_world, Eigen::Matrix3d::Identity(), kTableInstance);
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    const SceneObject& o = scene.objects[i];
    r.Draw(r.ClassMesh(o.class_id), P, X_camera_world * o.X_world_object, o.X_world_object.linear(),
           static_cast<std::uint32_t>(i + 1));
  }

  RenderedView view;
  view.X_world_camera = X_world_camera;
  view.intrinsics = k;
  const std::size_t n = static_cast<std::size_t>(k.width) * k.height;
  r.rgba.resize(n * 4);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadBuffer(GL_COLOR_ATTACHMENT0);
  glReadPixels(0, 0, k.width, k.height, GL_RGBA, GL_UNSIGNED_BYTE, r.rgba.data());
  view.rgb = ImageU8(k.width, k.height, 3);
  for (std::size_t i = 0; i < n; ++i) std::memcpy(&view.rgb.data[3 * i], &r.rgba[4 * i], 3);
  if (ground_truth) {
    // RGBA bytes in memory are the little-endian words themselves.
    static_assert(std::endian::native == std::endian::little);
    view.instance_id = ImageU32(k.width, k.height, 1);
    view.depth_m = ImageF32(k.width, k.height, 1);
    glReadBuffer(GL_COLOR_ATTACHMENT1);
    glReadPixels(0, 0, k.width, k.height, GL_RGBA, GL_UNSIGNED_BYTE, view.instance_id.data.data());
    glReadBuffer(GL_COLOR_ATTACHMENT2);
    glReadPixels(0, 0, k.width, k.height, GL_RGBA, GL_UNSIGNED_BYTE, view.depth_m.data.data());
  }
  const GLenum error = glGetError();
  if (error != GL_NO_ERROR) std::abort();  // a GL error here is a bug in this file
  return view;
}

StereoFrame Renderer::RenderStereo(const Scene& scene, const Eigen::Isometry3d& X_world_left,
                                   const StereoCameraConfig& camera, std::uint64_t noise_seed, bool ground_truth) {
  StereoFrame frame;
  frame.left = Render(scene, X_world_left, camera, DeriveSeed(noise_seed, "left"), ground_truth);
  const Eigen::Isometry3d X_world_right = X_world_left * Eigen::Translation3d(camera.baseline_m, 0, 0);
  frame.right = Render(scene, X_world_right, camera, DeriveSeed(noise_seed, "right"), ground_truth);
  return frame;
}

}  // namespace nextview::sim
