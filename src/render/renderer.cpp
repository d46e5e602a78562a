#include "render/renderer.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>

#include "render/camera.h"
#include "render/data_dir.h"
#include "render/gl_functions.h"
#include "render/gl_handle.h"
#include "render/gl_instances.h"
#include "render/gl_program.h"
#include "render/head_order.h"
#include "render/overlay.h"
#include "render/theme.h"
#include "render/trail_geometry.h"

namespace floc {
namespace {

/// A vertex buffer rewritten every frame. Its storage only grows (geometrically) and is
/// otherwise rewritten in place: the renderer keeps one set of these per readback slot, so
/// the frame that last used a buffer has finished (its pixels were read) before it is
/// rewritten and the driver never has to wait or allocate. (Orphaning with glBufferData
/// instead costs llvmpipe a fresh, page-faulting allocation per buffer and frame.)
struct StreamBuffer {
  GlBuffer buffer;
  GLsizeiptr capacity = 0;

  void upload(const GlFunctions& gl, const void* data, std::size_t bytes) {
    gl.BindBuffer(GL_ARRAY_BUFFER, buffer.get());
    const auto size = static_cast<GLsizeiptr>(bytes);
    if (size > capacity) {
      capacity = std::max<GLsizeiptr>({size, capacity + capacity / 2, 64 * 1024});
      gl.BufferData(GL_ARRAY_BUFFER, capacity, nullptr, GL_DYNAMIC_DRAW);
    }
    if (size > 0) gl.BufferSubData(GL_ARRAY_BUFFER, 0, size, data);
  }
};

/// Per-frame vertex data of one frame in flight, with the vertex arrays that read it.
struct StreamSet {
  StreamBuffer lines, trails, heads, overlay;
  GlVertexArray line_vao, trail_vao, head_vao, arrow_vao, overlay_vao, point_vao;
};

/// Points attribute `index` of the bound VAO at `components` floats at byte `offset` of the
/// buffer bound to GL_ARRAY_BUFFER, advancing per instance (divisor 1) or per vertex (0).
void float_attribute(const GlFunctions& gl, GLuint index, GLint components, std::size_t stride,
                     std::size_t offset, GLuint divisor) {
  gl.EnableVertexAttribArray(index);
  gl.VertexAttribPointer(index, components, GL_FLOAT, GL_FALSE, static_cast<GLsizei>(stride),
                         reinterpret_cast<const void*>(offset));
  gl.VertexAttribDivisor(index, divisor);
}

std::string asset_path(const char* file) {
  return data_directory("assets", "FLOC_ASSET_DIR", FLOC_ASSET_DIR) + "/" + file;
}

/// A colour target with its framebuffer, and depth when the scene is drawn into it directly.
/// The framebuffer is declared last, so it goes before its attachments.
struct Target {
  GlRenderbuffer color, depth;
  GlFramebuffer fbo;
};

/// One frame waiting for read_pixels(): its pixel buffer object, and once glReadPixels into it
/// was issued (`copied`), the fence after that.
struct ReadbackSlot {
  GlBuffer pbo;
  GLsizeiptr capacity = 0;
  GlFence fence;
  int width = 0, height = 0;
  std::size_t target = 0;  // the Target holding the frame until it is copied
  bool copied = false;
  std::vector<std::uint8_t> client;  // the pixels, when read back without a PBO
};

/// Maps the slot's PBO (which waits for its glReadPixels) and copies the frame into `rgba`.
void copy_from_pbo(const GlFunctions& gl, ReadbackSlot& slot, std::size_t bytes,
                   std::vector<std::uint8_t>& rgba) {
  gl.BindBuffer(GL_PIXEL_PACK_BUFFER, slot.pbo.get());
  const void* mapped =
      gl.MapBufferRange(GL_PIXEL_PACK_BUFFER, 0, static_cast<GLsizeiptr>(bytes), GL_MAP_READ_BIT);
  if (mapped == nullptr) {
    gl.BindBuffer(GL_PIXEL_PACK_BUFFER, 0);
    check_gl(gl, "glMapBufferRange of a readback buffer");
    throw std::runtime_error("GL: glMapBufferRange of a readback buffer returned null");
  }
  rgba.resize(bytes);
  std::memcpy(rgba.data(), mapped, bytes);
  gl.UnmapBuffer(GL_PIXEL_PACK_BUFFER);
  gl.BindBuffer(GL_PIXEL_PACK_BUFFER, 0);
  slot.fence.reset();
}

}  // namespace

// Every GL object of the renderer is held by a handle (gl_handle.h): destroying the Impl deletes
// them all, on the thread where the context is current (see the class comment).
struct Renderer::Impl {
  EglContext& context;
  const GlFunctions& gl;
  int width = 0, height = 0, samples = 1;
  GLint max_samples = 1;
  // Software GL (llvmpipe): a PBO buys no asynchrony (its glReadPixels is a memcpy on the
  // calling thread either way) and costs a second 8 MB copy at 1080p, so frames are read
  // straight into memory of their slot, which read_pixels() swaps out. A GPU keeps the PBOs.
  bool direct_readback = false;

  // Targets: multisampled colour + depth (samples > 1) resolved into a single-sample colour
  // target that the readback reads; with samples == 1 the scene is drawn straight into the
  // single-sample target, which then has a depth buffer. Two single-sample targets alternate,
  // so frame k can be drawn while frame k-1 still waits in the other to be copied out.
  Target msaa_target;
  std::array<Target, 2> targets{};

  // Heads as points, one vertex each where a quad takes four and two triangles: llvmpipe's
  // cost per head, whatever its size, is most of a dense frame's.
  GlProgram sphere_point_program, disc_point_program;
  float max_point_size = 1;  // GL_POINT_SIZE_RANGE
  HeadOrderScratch head_scratch;
  bool cull_hidden_heads = true;  // FLOC_HEAD_CULL=off draws every head (for the tests)
  GlProgram line_program, trail_program, sphere_program, disc_program, arrow_program, face_program,
      overlay_program, overlay_solid_program;
  std::array<StreamSet, kReadbackRing> streams{};
  std::size_t frame_index = 0;  // frames drawn so far; picks the StreamSet and the Target
  GlBuffer arrow_mesh, face_mesh;
  GlVertexArray face_vao;
  GLsizei arrow_vertices = 0, face_vertices = 0;

  GlTexture atlas;
  std::unique_ptr<Font> font;

  // Scratch kept between frames so steady-state frames allocate nothing.
  std::vector<TrailSegment> segments;
  std::vector<TrailInstance> trails, trail_piece;
  std::vector<LineInstance> lines;
  std::vector<HeadInstance> heads;

  std::array<ReadbackSlot, kReadbackRing> ring{};
  int ring_head = 0, ring_count = 0;

  Impl(EglContext& ctx, int w, int h, int msaa);
  void create_pipelines();
  void allocate_targets(int w, int h, int msaa);
  void release_targets();
  void draw(const FrameData& frame, const RenderSettings& settings, double movie_time,
            std::size_t index);
  void draw_overlay(const FrameData& frame, const RenderSettings& settings, StreamSet& set,
                    const Camera& camera);
  /// The overlay's font at the size `settings` asks for (rasterised again when it changes).
  const Font& overlay_font(const RenderSettings& settings);
  void resolve_and_queue(std::size_t target);
  void copy_out(ReadbackSlot& slot);
  void copy_out_newest();
  int clamp_samples(int msaa) const { return std::clamp(msaa, 1, std::max(max_samples, 1)); }
};

namespace {

/// How frames are read back: FLOC_READBACK=pbo or direct overrides the choice by renderer
/// (direct on software GL, PBOs on a GPU); the tests use it to run both paths on llvmpipe.
bool use_direct_readback(const EglContext& context) {
  const char* choice = std::getenv("FLOC_READBACK");
  if (choice != nullptr && std::strcmp(choice, "pbo") == 0) return false;
  if (choice != nullptr && std::strcmp(choice, "direct") == 0) return true;
  return context.software();
}

}  // namespace

Renderer::Impl::Impl(EglContext& ctx, int w, int h, int msaa)
    : context(ctx), gl(gl_functions()), direct_readback(use_direct_readback(ctx)) {
  const char* cull = std::getenv("FLOC_HEAD_CULL");
  cull_hidden_heads = !(cull != nullptr && std::strcmp(cull, "off") == 0);
  // Point sizes come from head.vert; FLOC_HEAD_POINTS=off keeps quads (for the tests).
  const char* points = std::getenv("FLOC_HEAD_POINTS");
  if (!(points != nullptr && std::strcmp(points, "off") == 0)) {
    GLfloat range[2] = {1, 1};
    gl.GetFloatv(GL_POINT_SIZE_RANGE, range);
    max_point_size = range[1];
  }
  gl.GetIntegerv(GL_MAX_SAMPLES, &max_samples);
  create_pipelines();
  allocate_targets(w, h, msaa);
  for (ReadbackSlot& slot : ring) slot.pbo = gl_generate<GlBuffer>(gl.GenBuffers);
  gl.Enable(GL_PROGRAM_POINT_SIZE);
  gl.BlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
  gl.PixelStorei(GL_PACK_ALIGNMENT, 1);
  gl.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
  check_gl(gl, "creating the renderer");
}

void Renderer::Impl::create_pipelines() {
  line_program = GlProgram(gl, "line.vert", "line.frag");
  trail_program = GlProgram(gl, "trail.vert", "trail.frag");
  sphere_program = GlProgram(gl, "head.vert", "head.frag");
  // A separate build rather than a uniform branch: llvmpipe would run both sides.
  disc_program = GlProgram(gl, "head.vert", "head.frag", "#define HEAD_DISC\n");
  sphere_point_program = GlProgram(gl, "head.vert", "head.frag", "#define HEAD_POINT\n");
  disc_point_program =
      GlProgram(gl, "head.vert", "head.frag", "#define HEAD_POINT\n#define HEAD_DISC\n");
  arrow_program = GlProgram(gl, "arrow.vert", "arrow.frag");
  face_program = GlProgram(gl, "face.vert", "face.frag");
  overlay_program = GlProgram(gl, "overlay.vert", "overlay.frag");
  // Panels, axes, the curve and the legend need no atlas lookup, which on llvmpipe costs
  // more than the rest of their fragment's work: most overlay pixels are drawn without it.
  overlay_solid_program = GlProgram(gl, "overlay.vert", "overlay.frag", "#define OVERLAY_SOLID\n");

  arrow_mesh = gl_generate<GlBuffer>(gl.GenBuffers);
  face_mesh = gl_generate<GlBuffer>(gl.GenBuffers);
  face_vao = gl_generate<GlVertexArray>(gl.GenVertexArrays);

  const std::vector<float> cone = arrow_cone_mesh(18);
  arrow_vertices = static_cast<GLsizei>(cone.size() / 6);
  gl.BindBuffer(GL_ARRAY_BUFFER, arrow_mesh.get());
  gl.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(cone.size() * sizeof(float)), cone.data(),
                GL_STATIC_DRAW);

  const std::vector<float> faces = unit_cube_faces();
  face_vertices = static_cast<GLsizei>(faces.size() / 3);
  gl.BindVertexArray(face_vao.get());
  gl.BindBuffer(GL_ARRAY_BUFFER, face_mesh.get());
  gl.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(faces.size() * sizeof(float)),
                faces.data(), GL_STATIC_DRAW);
  float_attribute(gl, 0, 3, 3 * sizeof(float), 0, 0);

  // The stream buffers keep their names when their storage grows, so each set's vertex
  // layouts are set once, here.
  for (StreamSet& set : streams) {
    for (StreamBuffer* stream : {&set.lines, &set.trails, &set.heads, &set.overlay}) {
      stream->buffer = gl_generate<GlBuffer>(gl.GenBuffers);
    }
    for (GlVertexArray* vao : {&set.line_vao, &set.trail_vao, &set.head_vao, &set.arrow_vao,
                               &set.overlay_vao, &set.point_vao}) {
      *vao = gl_generate<GlVertexArray>(gl.GenVertexArrays);
    }

    gl.BindVertexArray(set.line_vao.get());
    gl.BindBuffer(GL_ARRAY_BUFFER, set.lines.buffer.get());
    constexpr std::size_t kLine = sizeof(LineInstance);
    float_attribute(gl, 0, 3, kLine, offsetof(LineInstance, start), 1);
    float_attribute(gl, 1, 3, kLine, offsetof(LineInstance, end), 1);
    float_attribute(gl, 2, 4, kLine, offsetof(LineInstance, color), 1);
    float_attribute(gl, 3, 1, kLine, offsetof(LineInstance, width), 1);

    gl.BindVertexArray(set.trail_vao.get());
    gl.BindBuffer(GL_ARRAY_BUFFER, set.trails.buffer.get());
    constexpr std::size_t kTrail = sizeof(TrailInstance);
    float_attribute(gl, 0, 3, kTrail, offsetof(TrailInstance, prev), 1);
    float_attribute(gl, 1, 3, kTrail, offsetof(TrailInstance, start), 1);
    float_attribute(gl, 2, 3, kTrail, offsetof(TrailInstance, end), 1);
    float_attribute(gl, 3, 3, kTrail, offsetof(TrailInstance, next), 1);
    float_attribute(gl, 4, 3, kTrail, offsetof(TrailInstance, color), 1);
    float_attribute(gl, 5, 4, kTrail, offsetof(TrailInstance, fade), 1);

    gl.BindVertexArray(set.head_vao.get());
    gl.BindBuffer(GL_ARRAY_BUFFER, set.heads.buffer.get());
    constexpr std::size_t kHead = sizeof(HeadInstance);
    float_attribute(gl, 0, 3, kHead, offsetof(HeadInstance, centre), 1);
    float_attribute(gl, 1, 3, kHead, offsetof(HeadInstance, color), 1);
    float_attribute(gl, 2, 1, kHead, offsetof(HeadInstance, radius), 1);

    gl.BindVertexArray(set.point_vao.get());
    float_attribute(gl, 0, 3, kHead, offsetof(HeadInstance, centre), 0);
    float_attribute(gl, 1, 3, kHead, offsetof(HeadInstance, color), 0);
    float_attribute(gl, 2, 1, kHead, offsetof(HeadInstance, radius), 0);

    gl.BindVertexArray(set.arrow_vao.get());
    gl.BindBuffer(GL_ARRAY_BUFFER, arrow_mesh.get());
    float_attribute(gl, 0, 3, 6 * sizeof(float), 0, 0);
    float_attribute(gl, 1, 3, 6 * sizeof(float), 3 * sizeof(float), 0);
    gl.BindBuffer(GL_ARRAY_BUFFER, set.heads.buffer.get());
    float_attribute(gl, 2, 3, kHead, offsetof(HeadInstance, centre), 1);
    float_attribute(gl, 3, 3, kHead, offsetof(HeadInstance, direction), 1);
    float_attribute(gl, 4, 3, kHead, offsetof(HeadInstance, color), 1);
    float_attribute(gl, 5, 1, kHead, offsetof(HeadInstance, radius), 1);

    gl.BindVertexArray(set.overlay_vao.get());
    gl.BindBuffer(GL_ARRAY_BUFFER, set.overlay.buffer.get());
    constexpr std::size_t kOverlay = sizeof(OverlayVertex);
    float_attribute(gl, 0, 2, kOverlay, offsetof(OverlayVertex, x), 0);
    float_attribute(gl, 1, 2, kOverlay, offsetof(OverlayVertex, u), 0);
    float_attribute(gl, 2, 4, kOverlay, offsetof(OverlayVertex, r), 0);
  }
  gl.BindVertexArray(0);
  gl.BindBuffer(GL_ARRAY_BUFFER, 0);

  atlas = gl_generate<GlTexture>(gl.GenTextures);
  gl.BindTexture(GL_TEXTURE_2D, atlas.get());
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  gl.BindTexture(GL_TEXTURE_2D, 0);
}

void Renderer::Impl::release_targets() {
  msaa_target = Target{};
  for (Target& t : targets) t = Target{};
}

void Renderer::Impl::allocate_targets(int w, int h, int msaa) {
  GLint max_size = 0;
  gl.GetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &max_size);
  if (w < 1 || h < 1 || w > max_size || h > max_size) {
    throw std::invalid_argument("Renderer: frame size " + std::to_string(w) + "x" +
                                std::to_string(h) + " is outside 1.." + std::to_string(max_size) +
                                " (GL_MAX_RENDERBUFFER_SIZE)");
  }
  copy_out_newest();  // a frame still in a target must leave it before the target goes
  release_targets();
  width = w;
  height = h;
  samples = clamp_samples(msaa);

  auto renderbuffer = [&](GLenum format, GLsizei count) {
    GlRenderbuffer buffer = gl_generate<GlRenderbuffer>(gl.GenRenderbuffers);
    gl.BindRenderbuffer(GL_RENDERBUFFER, buffer.get());
    if (count > 1) {
      gl.RenderbufferStorageMultisample(GL_RENDERBUFFER, count, format, w, h);
    } else {
      gl.RenderbufferStorage(GL_RENDERBUFFER, format, w, h);
    }
    return buffer;
  };
  // A new framebuffer for the target's renderbuffers; throws if it is incomplete.
  auto attach = [&](Target& target, const char* what) {
    target.fbo = gl_generate<GlFramebuffer>(gl.GenFramebuffers);
    gl.BindFramebuffer(GL_FRAMEBUFFER, target.fbo.get());
    gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER,
                               target.color.get());
    if (target.depth) {
      gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER,
                                 target.depth.get());
    }
    const GLenum status = gl.CheckFramebufferStatus(GL_FRAMEBUFFER);
    if (status != GL_FRAMEBUFFER_COMPLETE) {
      char code[16];
      std::snprintf(code, sizeof code, "0x%04X", status);
      throw std::runtime_error(std::string("GL: the ") + what + " framebuffer (" +
                               std::to_string(w) + "x" + std::to_string(h) + ", " +
                               std::to_string(samples) + " samples) is incomplete: " + code);
    }
  };

  // Plain RGBA8: the shaders write sRGB-encoded colour and blending happens in that space
  // (common.glsl says why); sRGB targets would cost llvmpipe a decode and encode per pixel.
  if (samples > 1) {
    msaa_target.color = renderbuffer(GL_RGBA8, samples);
    msaa_target.depth = renderbuffer(GL_DEPTH_COMPONENT24, samples);
    attach(msaa_target, "multisampled");
  }
  for (Target& t : targets) {
    t.color = renderbuffer(GL_RGBA8, 1);
    if (samples == 1) t.depth = renderbuffer(GL_DEPTH_COMPONENT24, 1);
    attach(t, samples > 1 ? "resolve" : "single-sample");
  }
  gl.BindRenderbuffer(GL_RENDERBUFFER, 0);
  gl.BindFramebuffer(GL_FRAMEBUFFER, 0);
  check_gl(gl, "allocating the render targets");
}

void Renderer::Impl::draw(const FrameData& frame, const RenderSettings& settings, double movie_time,
                          std::size_t index) {
  // With periodic images the farthest thing drawn is an image's far corner.
  const double reach = settings.images ? 0.9 + 0.35 * std::sqrt(3.0) : 0.9;
  Camera camera =
      make_camera(settings.camera, frame.box, width, height, movie_time, frame.time, reach);
  if (settings.camera.fit == CameraFit::kClear && overlay_shown(settings.overlay, frame.time))
    camera =
        fit_clear_of(camera, frame.box, overlay_panels(frame, settings, overlay_font(settings)));
  constexpr float kImageFade = 0.6f;  // how far images fade towards the background
  // Flipping y in clip space makes GL's bottom-up rows come out top-down: the readback is
  // then in image order with no copy. Triangle winding flips too; nothing here is culled.
  const glm::mat4 projection =
      glm::scale(glm::mat4(1.0f), glm::vec3(1.0f, -1.0f, 1.0f)) * camera.projection;
  const glm::mat4 view_projection = projection * camera.view;
  const float pixel_scale = static_cast<float>(height) / 1080.0f;
  const auto viewport_w = static_cast<float>(width), viewport_h = static_cast<float>(height);
  // At most kReadbackRing - 1 frames are in flight when this one is drawn (render() refuses
  // more), so the set it gets was last used by a frame whose pixels were already read.
  StreamSet& set = streams[index % kReadbackRing];
  const Target& target = targets[index % targets.size()];

  // Depth: only arrow heads need a depth buffer (a cone's far side must not show through its
  // near side). Spheres and discs are drawn last, far to near, over everything but the
  // overlay: a head then hides the lines and trails behind it, and also the few pixels of a
  // trail passing in front of it. That saves clearing and testing a depth buffer, about a
  // fifth of a 1080p frame on llvmpipe.
  const bool use_depth = settings.head_shape == HeadShape::kArrow;
  gl.BindFramebuffer(GL_FRAMEBUFFER, samples > 1 ? msaa_target.fbo.get() : target.fbo.get());
  gl.Viewport(0, 0, width, height);
  gl.DepthMask(GL_TRUE);
  const FrameColors colors = frame_colors(settings);
  gl.ClearColor(srgb_encode(colors.background[0]), srgb_encode(colors.background[1]),
                srgb_encode(colors.background[2]), 1.0f);
  gl.ClearDepth(1.0);
  gl.Clear(use_depth ? GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT : GL_COLOR_BUFFER_BIT);
  gl.Enable(GL_BLEND);
  if (use_depth) {
    gl.Enable(GL_DEPTH_TEST);
    gl.DepthFunc(GL_LEQUAL);
  } else {
    gl.Disable(GL_DEPTH_TEST);
  }

  // 1. Faint walls first, behind everything else; they write no depth.
  if (settings.cube_faces) {
    gl.DepthMask(GL_FALSE);
    gl.UseProgram(face_program.id());
    gl.UniformMatrix4fv(face_program.uniform("u_view_projection"), 1, GL_FALSE,
                        glm::value_ptr(view_projection));
    gl.Uniform1f(face_program.uniform("u_box"), static_cast<float>(frame.box));
    gl.Uniform4f(face_program.uniform("u_color"), srgb_encode(colors.cube[0]),
                 srgb_encode(colors.cube[1]), srgb_encode(colors.cube[2]), 0.025f);
    gl.BindVertexArray(face_vao.get());
    gl.DrawArrays(GL_TRIANGLES, 0, face_vertices);
  }

  // Heads: with depth (arrows) drawn before the translucent lines and trails, which are then
  // hidden behind heads but never hide one another; without, drawn after them, far to near.
  const std::vector<Rgb> agent_rgb = agent_colors(frame, settings);
  const float pixels_per_metre_at_unit_depth =
      0.5f * viewport_h * std::abs(camera.projection[1][1]);
  auto draw_heads = [&] {
    build_head_instances(frame, settings, agent_rgb, heads);
    if (frame.highlighted.size() == heads.size()) {
      // The others fade towards the background (heads are opaque).
      const auto keep = static_cast<float>(settings.others_alpha);
      for (std::size_t i = 0; i < heads.size(); ++i)
        if (!frame.highlighted[i])
          for (std::size_t c = 0; c < 3; ++c)
            heads[i].color[c] =
                colors.background[c] + keep * (heads[i].color[c] - colors.background[c]);
    }
    if (settings.images)
      add_periodic_images(heads, static_cast<float>(frame.box), colors.background, kImageFade);
    // Spheres and discs: far to near, without the heads nothing would show of, as points
    // when every one fits in the frame (see head_order.h).
    HeadOrder order;
    if (!use_depth) {
      HeadView hv;
      hv.view = camera.view;
      hv.projection = projection;
      hv.eye = camera.eye;
      hv.forward = camera.forward;
      hv.orthographic = camera.orthographic;
      hv.width = width;
      hv.height = height;
      hv.pixels_per_metre_at_unit_depth = pixels_per_metre_at_unit_depth;
      // Multisampled points are rasterised as squares of samples whose gl_PointCoord does not
      // follow the quad's (llvmpipe): points only for single-sample frames, software GL's.
      hv.max_point_size = samples == 1 ? max_point_size : 1.0f;
      order = order_heads(heads, hv, cull_hidden_heads, head_scratch);
    }
    if (heads.empty()) return;
    gl.DepthMask(use_depth ? GL_TRUE : GL_FALSE);
    set.heads.upload(gl, heads.data(), heads.size() * sizeof(HeadInstance));
    const auto count = static_cast<GLsizei>(heads.size());
    const int orthographic = camera.orthographic ? 1 : 0;
    if (settings.head_shape == HeadShape::kArrow) {
      gl.UseProgram(arrow_program.id());
      gl.UniformMatrix4fv(arrow_program.uniform("u_view"), 1, GL_FALSE,
                          glm::value_ptr(camera.view));
      gl.UniformMatrix4fv(arrow_program.uniform("u_projection"), 1, GL_FALSE,
                          glm::value_ptr(projection));
      gl.Uniform1i(arrow_program.uniform("u_orthographic"), orthographic);
      gl.BindVertexArray(set.arrow_vao.get());
      gl.DrawArraysInstanced(GL_TRIANGLES, 0, arrow_vertices, count);
      return;
    }
    const bool disc = settings.head_shape == HeadShape::kDisc;
    const GlProgram& program = order.points ? (disc ? disc_point_program : sphere_point_program)
                                            : (disc ? disc_program : sphere_program);
    gl.UseProgram(program.id());
    gl.UniformMatrix4fv(program.uniform("u_view"), 1, GL_FALSE, glm::value_ptr(camera.view));
    gl.UniformMatrix4fv(program.uniform("u_projection"), 1, GL_FALSE, glm::value_ptr(projection));
    gl.Uniform1i(program.uniform("u_orthographic"), orthographic);
    gl.Uniform1f(program.uniform("u_pixels_per_metre_at_unit_depth"),
                 pixels_per_metre_at_unit_depth);
    if (order.points) {
      gl.BindVertexArray(set.point_vao.get());
      gl.DrawArrays(GL_POINTS, 0, count);
    } else {
      gl.BindVertexArray(set.head_vao.get());
      gl.DrawArraysInstanced(GL_TRIANGLE_STRIP, 0, 4, count);
    }
  };
  if (use_depth) draw_heads();

  // 2. Floor grid and cube edges, 3. trails: translucent, no depth writes.
  gl.DepthMask(GL_FALSE);
  build_cube_lines(frame.box, settings, pixel_scale, lines);
  set.lines.upload(gl, lines.data(), lines.size() * sizeof(LineInstance));
  gl.UseProgram(line_program.id());
  gl.UniformMatrix4fv(line_program.uniform("u_view_projection"), 1, GL_FALSE,
                      glm::value_ptr(view_projection));
  gl.Uniform2f(line_program.uniform("u_viewport"), viewport_w, viewport_h);
  gl.BindVertexArray(set.line_vao.get());
  gl.DrawArraysInstanced(GL_TRIANGLE_STRIP, 0, 4, static_cast<GLsizei>(lines.size()));

  const float max_age = frame.trail_age.empty()
                            ? 0.0f
                            : *std::max_element(frame.trail_age.begin(), frame.trail_age.end());
  // The trails of `age` seconds of the agents `pick` selects, `alpha` as strong, appended to
  // `trails`.
  trails.clear();
  auto add_trails = [&](float age, const std::vector<std::uint8_t>* pick, std::uint8_t want,
                        float alpha) {
    segments.clear();
    if (age > 0) build_trail_segments(frame, age, segments, pick, want);
    if (settings.trail_tolerance > 0) {
      // Trails a few pixels long need a few quads, not one per sample: on llvmpipe every
      // primitive costs its set-up whatever its size.
      merge_subpixel_pieces(segments, view_projection, width, height,
                            static_cast<float>(settings.trail_tolerance));
    }
    if (segments.empty()) return;
    build_trail_instances(segments, agent_rgb, age,
                          static_cast<float>(settings.trail_width) * pixel_scale, trail_piece);
    for (TrailInstance& t : trail_piece) {
      t.fade[0] *= alpha;
      t.fade[1] *= alpha;
    }
    trails.insert(trails.end(), trail_piece.begin(), trail_piece.end());
  };
  const bool picked = frame.highlighted.size() == static_cast<std::size_t>(frame.agents);
  if (picked) {
    // Highlights: the others' shorter, fainter trails first, the highlighted ones over them.
    add_trails(std::min(frame.others_trail, max_age), &frame.highlighted, 0,
               static_cast<float>(settings.others_alpha));
    add_trails(max_age, &frame.highlighted, 1, 1.0f);
  } else {
    add_trails(max_age, nullptr, 1, 1.0f);
  }
  if (!trails.empty()) {
    if (settings.images) add_periodic_images(trails, static_cast<float>(frame.box), kImageFade);
    set.trails.upload(gl, trails.data(), trails.size() * sizeof(TrailInstance));
    gl.UseProgram(trail_program.id());
    gl.UniformMatrix4fv(trail_program.uniform("u_view_projection"), 1, GL_FALSE,
                        glm::value_ptr(view_projection));
    gl.Uniform2f(trail_program.uniform("u_viewport"), viewport_w, viewport_h);
    gl.BindVertexArray(set.trail_vao.get());
    gl.DrawArraysInstanced(GL_TRIANGLE_STRIP, 0, 4, static_cast<GLsizei>(trails.size()));
  }

  if (!use_depth) draw_heads();

  // 4. The overlay on top, in pixel space.
  gl.Disable(GL_DEPTH_TEST);
  draw_overlay(frame, settings, set, camera);
  gl.DepthMask(GL_TRUE);
  gl.BindVertexArray(0);
}

const Font& Renderer::Impl::overlay_font(const RenderSettings& settings) {
  const float size = overlay_font_size(settings);
  if (!font || font->pixel_height() != size) {
    font = std::make_unique<Font>(asset_path("DejaVuSansMono.ttf"), size);
    gl.BindTexture(GL_TEXTURE_2D, atlas.get());
    gl.TexImage2D(GL_TEXTURE_2D, 0, GL_R8, font->atlas_width(), font->atlas_height(), 0, GL_RED,
                  GL_UNSIGNED_BYTE, font->atlas().data());
  }
  return *font;
}

void Renderer::Impl::draw_overlay(const FrameData& frame, const RenderSettings& settings,
                                  StreamSet& set, const Camera& camera) {
  if (!overlay_shown(settings.overlay, frame.time)) return;
  // build_overlay lays out for settings.width x height; the targets have that size already.
  const Font& f = overlay_font(settings);
  const std::vector<OverlayVertex> vertices = build_overlay(frame, settings, f, &camera);
  if (vertices.empty()) return;
  set.overlay.upload(gl, vertices.data(), vertices.size() * sizeof(OverlayVertex));
  for (const GlProgram* program : {&overlay_solid_program, &overlay_program}) {
    gl.UseProgram(program->id());
    gl.Uniform2f(program->uniform("u_viewport"), static_cast<float>(width),
                 static_cast<float>(height));
    gl.Uniform1f(program->uniform("u_flip_y"), 1.0f);  // see draw(): rows are top-down
  }
  gl.Uniform1i(overlay_program.uniform("u_atlas"), 0);
  gl.ActiveTexture(GL_TEXTURE0);
  gl.BindTexture(GL_TEXTURE_2D, atlas.get());
  gl.BindVertexArray(set.overlay_vao.get());
  // Painter's order, in runs of solid triangles (every corner on the white texel) and
  // glyph triangles, each run with its program.
  const auto white = font->white_uv();
  auto solid = [&](std::size_t triangle) {
    for (std::size_t k = 3 * triangle; k < 3 * triangle + 3; ++k) {
      if (vertices[k].u != white[0] || vertices[k].v != white[1]) return false;
    }
    return true;
  };
  const std::size_t triangles = vertices.size() / 3;
  const GlProgram* current = nullptr;
  for (std::size_t first = 0; first < triangles;) {
    const bool run_solid = solid(first);
    std::size_t end = first + 1;
    while (end < triangles && solid(end) == run_solid) ++end;
    const GlProgram* program = run_solid ? &overlay_solid_program : &overlay_program;
    if (program != current) gl.UseProgram(program->id());
    current = program;
    gl.DrawArrays(GL_TRIANGLES, static_cast<GLint>(3 * first),
                  static_cast<GLsizei>(3 * (end - first)));
    first = end;
  }
}

void Renderer::Impl::resolve_and_queue(std::size_t target) {
  if (samples > 1) {
    gl.BindFramebuffer(GL_READ_FRAMEBUFFER, msaa_target.fbo.get());
    gl.BindFramebuffer(GL_DRAW_FRAMEBUFFER, targets[target].fbo.get());
    gl.BlitFramebuffer(0, 0, width, height, 0, 0, width, height, GL_COLOR_BUFFER_BIT, GL_NEAREST);
  }
  // Hand the frame to the GL now: on llvmpipe this starts its rasteriser threads on it.
  gl.Flush();
  // Only then copy out the previous frame. glReadPixels into a PBO is asynchronous on a GPU,
  // but llvmpipe waits in it for that frame's rasterisation; issued here, that wait overlaps
  // this frame's rasterisation, and the CPU work of this frame overlapped the previous one's.
  copy_out_newest();
  ReadbackSlot& slot = ring[static_cast<std::size_t>((ring_head + ring_count) % kReadbackRing)];
  slot.width = width;
  slot.height = height;
  slot.target = target;
  slot.copied = false;
  ++ring_count;
  check_gl(gl, "rendering a frame");
}

void Renderer::Impl::copy_out_newest() {
  if (ring_count == 0) return;
  ReadbackSlot& newest =
      ring[static_cast<std::size_t>((ring_head + ring_count - 1) % kReadbackRing)];
  if (!newest.copied) copy_out(newest);
}

void Renderer::Impl::copy_out(ReadbackSlot& slot) {
  const auto bytes = static_cast<GLsizeiptr>(slot.width) * slot.height * 4;
  if (direct_readback) {
    // glReadPixels into memory this slot owns; read_pixels() swaps it out, no second copy.
    slot.client.resize(static_cast<std::size_t>(bytes));
    gl.BindFramebuffer(GL_READ_FRAMEBUFFER, targets[slot.target].fbo.get());
    gl.ReadPixels(0, 0, slot.width, slot.height, GL_RGBA, GL_UNSIGNED_BYTE, slot.client.data());
    slot.copied = true;
    return;
  }
  gl.BindBuffer(GL_PIXEL_PACK_BUFFER, slot.pbo.get());
  if (slot.capacity != bytes) {
    gl.BufferData(GL_PIXEL_PACK_BUFFER, bytes, nullptr, GL_STREAM_READ);
    slot.capacity = bytes;
  }
  gl.BindFramebuffer(GL_READ_FRAMEBUFFER, targets[slot.target].fbo.get());
  gl.ReadPixels(0, 0, slot.width, slot.height, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
  gl.BindBuffer(GL_PIXEL_PACK_BUFFER, 0);
  slot.fence = GlFence(gl.FenceSync(GL_SYNC_GPU_COMMANDS_COMPLETE, 0));
  slot.copied = true;
  gl.Flush();
}

Renderer::Renderer(EglContext& context, int width, int height, int msaa_samples)
    : impl_(std::make_unique<Impl>(context, width, height, msaa_samples)) {}

Renderer::~Renderer() = default;

void Renderer::render(const FrameData& frame, const RenderSettings& settings, double movie_time) {
  Impl& r = *impl_;
  if (r.ring_count == kReadbackRing) {
    throw std::logic_error("Renderer::render: " + std::to_string(kReadbackRing) +
                           " frames are waiting for read_pixels(); read one first");
  }
  check_frame_data(frame);  // before any GL call, so a bad frame leaves no half-drawn state
  if (settings.width != r.width || settings.height != r.height ||
      r.clamp_samples(settings.samples) != r.samples) {
    r.allocate_targets(settings.width, settings.height, settings.samples);
  }
  // Frames alternate between the two targets: the previous one may still be waiting in
  // the other to be copied out (see resolve_and_queue).
  const std::size_t index = r.frame_index++;
  r.draw(frame, settings, movie_time, index);
  r.resolve_and_queue(index % r.targets.size());
}

bool Renderer::pixels_ready() {
  Impl& r = *impl_;
  if (r.ring_count == 0) return false;
  const ReadbackSlot& slot = r.ring[static_cast<std::size_t>(r.ring_head)];
  if (!slot.copied) return false;
  if (r.direct_readback) return true;  // glReadPixels has already returned the pixels
  const GLenum result = r.gl.ClientWaitSync(slot.fence.get(), 0, 0);
  return result == GL_ALREADY_SIGNALED || result == GL_CONDITION_SATISFIED;
}

bool Renderer::read_pixels(std::vector<std::uint8_t>& rgba, int* width, int* height) {
  Impl& r = *impl_;
  if (r.ring_count == 0) return false;
  ReadbackSlot& slot = r.ring[static_cast<std::size_t>(r.ring_head)];
  if (!slot.copied) r.copy_out(slot);  // the newest frame, when nothing was rendered after it
  // No glClientWaitSync on the fence: mapping synchronises implicitly and waits exactly for
  // the copy. (llvmpipe signals a fence only when everything queued before it is done, which
  // here includes the whole next frame; waiting on it would throw the overlap away.)
  const auto bytes =
      static_cast<std::size_t>(slot.width) * static_cast<std::size_t>(slot.height) * 4;
  const GlFunctions& gl = r.gl;
  if (r.direct_readback) {
    rgba.swap(slot.client);  // the caller's old buffer is reused for a later frame
  } else {
    copy_from_pbo(gl, slot, bytes, rgba);
  }
  if (width != nullptr) *width = slot.width;
  if (height != nullptr) *height = slot.height;
  r.ring_head = (r.ring_head + 1) % kReadbackRing;
  --r.ring_count;
  return true;
}

void Renderer::finish(std::vector<std::vector<std::uint8_t>>& frames) {
  std::vector<std::uint8_t> rgba;
  while (read_pixels(rgba)) frames.push_back(rgba);
}

int Renderer::pending() const {
  return impl_->ring_count;
}
int Renderer::width() const {
  return impl_->width;
}
int Renderer::height() const {
  return impl_->height;
}
int Renderer::samples() const {
  return impl_->samples;
}
const std::string& Renderer::vendor() const {
  return impl_->context.vendor();
}
const std::string& Renderer::renderer() const {
  return impl_->context.renderer();
}

}  // namespace floc
