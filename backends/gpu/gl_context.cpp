#include "tiled_ecm/backends/gpu/gl_context.h"

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GL/glcorearb.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <fmt/format.h>

namespace tecm::gpu {
namespace {

/// The GL entry points the renderer uses, from eglGetProcAddress
/// (EGL_KHR_client_get_all_proc_addresses: core functions too).
struct GlApi {
  PFNGLGETSTRINGPROC GetString;
  PFNGLGETINTEGERVPROC GetIntegerv;
  PFNGLGETERRORPROC GetError;
  PFNGLGENFRAMEBUFFERSPROC GenFramebuffers;
  PFNGLDELETEFRAMEBUFFERSPROC DeleteFramebuffers;
  PFNGLBINDFRAMEBUFFERPROC BindFramebuffer;
  PFNGLGENRENDERBUFFERSPROC GenRenderbuffers;
  PFNGLDELETERENDERBUFFERSPROC DeleteRenderbuffers;
  PFNGLBINDRENDERBUFFERPROC BindRenderbuffer;
  PFNGLRENDERBUFFERSTORAGEPROC RenderbufferStorage;
  PFNGLFRAMEBUFFERRENDERBUFFERPROC FramebufferRenderbuffer;
  PFNGLCHECKFRAMEBUFFERSTATUSPROC CheckFramebufferStatus;
  PFNGLCREATESHADERPROC CreateShader;
  PFNGLDELETESHADERPROC DeleteShader;
  PFNGLSHADERSOURCEPROC ShaderSource;
  PFNGLCOMPILESHADERPROC CompileShader;
  PFNGLGETSHADERIVPROC GetShaderiv;
  PFNGLGETSHADERINFOLOGPROC GetShaderInfoLog;
  PFNGLCREATEPROGRAMPROC CreateProgram;
  PFNGLDELETEPROGRAMPROC DeleteProgram;
  PFNGLATTACHSHADERPROC AttachShader;
  PFNGLLINKPROGRAMPROC LinkProgram;
  PFNGLGETPROGRAMIVPROC GetProgramiv;
  PFNGLGETPROGRAMINFOLOGPROC GetProgramInfoLog;
  PFNGLUSEPROGRAMPROC UseProgram;
  PFNGLGETUNIFORMLOCATIONPROC GetUniformLocation;
  PFNGLUNIFORM1FPROC Uniform1f;
  PFNGLUNIFORM2FPROC Uniform2f;
  PFNGLGENVERTEXARRAYSPROC GenVertexArrays;
  PFNGLDELETEVERTEXARRAYSPROC DeleteVertexArrays;
  PFNGLBINDVERTEXARRAYPROC BindVertexArray;
  PFNGLGENBUFFERSPROC GenBuffers;
  PFNGLDELETEBUFFERSPROC DeleteBuffers;
  PFNGLBINDBUFFERPROC BindBuffer;
  PFNGLBUFFERDATAPROC BufferData;
  PFNGLVERTEXATTRIBPOINTERPROC VertexAttribPointer;
  PFNGLVERTEXATTRIBIPOINTERPROC VertexAttribIPointer;
  PFNGLENABLEVERTEXATTRIBARRAYPROC EnableVertexAttribArray;
  PFNGLVERTEXATTRIBDIVISORPROC VertexAttribDivisor;
  PFNGLDRAWARRAYSINSTANCEDPROC DrawArraysInstanced;
  PFNGLVIEWPORTPROC Viewport;
  PFNGLENABLEPROC Enable;
  PFNGLDISABLEPROC Disable;
  PFNGLDEPTHFUNCPROC DepthFunc;
  PFNGLCLEARBUFFERUIVPROC ClearBufferuiv;
  PFNGLCLEARBUFFERFVPROC ClearBufferfv;
  PFNGLREADPIXELSPROC ReadPixels;
  PFNGLPIXELSTOREIPROC PixelStorei;
  PFNGLREADBUFFERPROC ReadBuffer;
  PFNGLDRAWBUFFERSPROC DrawBuffers;
  PFNGLFINISHPROC Finish;
};

struct Device {
  Status status;
  EGLDisplay display = EGL_NO_DISPLAY;
  GlDeviceInfo info;
  GlApi gl{};
};

template <typename F>
bool load(F& f, const char* name) {
  f = reinterpret_cast<F>(eglGetProcAddress(name));
  return f != nullptr;
}

bool load_api(GlApi& g, std::string& missing) {
#define TECM_GL(name)                                   \
  if (!load(g.name, "gl" #name)) {                      \
    missing = "gl" #name;                               \
    return false;                                       \
  }
  TECM_GL(GetString) TECM_GL(GetIntegerv) TECM_GL(GetError) TECM_GL(GenFramebuffers) TECM_GL(DeleteFramebuffers)
  TECM_GL(BindFramebuffer) TECM_GL(GenRenderbuffers) TECM_GL(DeleteRenderbuffers) TECM_GL(BindRenderbuffer)
  TECM_GL(RenderbufferStorage) TECM_GL(FramebufferRenderbuffer) TECM_GL(CheckFramebufferStatus) TECM_GL(CreateShader)
  TECM_GL(DeleteShader) TECM_GL(ShaderSource) TECM_GL(CompileShader) TECM_GL(GetShaderiv) TECM_GL(GetShaderInfoLog)
  TECM_GL(CreateProgram) TECM_GL(DeleteProgram) TECM_GL(AttachShader) TECM_GL(LinkProgram) TECM_GL(GetProgramiv)
  TECM_GL(GetProgramInfoLog) TECM_GL(UseProgram) TECM_GL(GetUniformLocation) TECM_GL(Uniform1f) TECM_GL(Uniform2f)
  TECM_GL(GenVertexArrays) TECM_GL(DeleteVertexArrays) TECM_GL(BindVertexArray) TECM_GL(GenBuffers)
  TECM_GL(DeleteBuffers) TECM_GL(BindBuffer) TECM_GL(BufferData) TECM_GL(VertexAttribPointer)
  TECM_GL(VertexAttribIPointer) TECM_GL(EnableVertexAttribArray) TECM_GL(VertexAttribDivisor)
  TECM_GL(DrawArraysInstanced) TECM_GL(Viewport) TECM_GL(Enable) TECM_GL(Disable) TECM_GL(DepthFunc)
  TECM_GL(ClearBufferuiv) TECM_GL(ClearBufferfv) TECM_GL(ReadPixels) TECM_GL(PixelStorei) TECM_GL(ReadBuffer)
  TECM_GL(DrawBuffers) TECM_GL(Finish)
#undef TECM_GL
  return true;
}

std::string egl_error() { return fmt::format("0x{:04x}", static_cast<unsigned>(eglGetError())); }

const EGLint kContextAttribs[] = {EGL_CONTEXT_MAJOR_VERSION,
                                  4,
                                  EGL_CONTEXT_MINOR_VERSION,
                                  5,
                                  EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                  EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                  EGL_NONE};

bool has_extension(const char* list, const char* name) {
  if (!list) return false;
  const std::size_t n = std::strlen(name);
  for (const char* p = list; (p = std::strstr(p, name)) != nullptr; p += n)
    if ((p == list || p[-1] == ' ') && (p[n] == ' ' || p[n] == '\0')) return true;
  return false;
}

/// Tries to initialise `display`; on success the device is chosen.
bool try_display(Device& d, EGLDisplay display, const char* platform, std::string& tried) {
  EGLint major = 0, minor = 0;
  if (display == EGL_NO_DISPLAY || !eglInitialize(display, &major, &minor)) {
    tried += std::string(tried.empty() ? "" : "; ") + platform + ": no display (EGL error " + egl_error() + ")";
    return false;
  }
  if (!eglBindAPI(EGL_OPENGL_API)) {
    tried += std::string(tried.empty() ? "" : "; ") + platform + ": no desktop OpenGL API";
    return false;
  }
  EGLContext probe = eglCreateContext(display, EGL_NO_CONFIG_KHR, EGL_NO_CONTEXT, kContextAttribs);
  if (probe == EGL_NO_CONTEXT) {
    tried += std::string(tried.empty() ? "" : "; ") + platform + ": no OpenGL 4.5 core context (EGL error " +
             egl_error() + ")";
    return false;
  }
  if (!eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, probe)) {
    eglDestroyContext(display, probe);
    tried += std::string(tried.empty() ? "" : "; ") + platform + ": a context without a surface cannot be made current";
    return false;
  }
  std::string missing;
  const bool loaded = load_api(d.gl, missing);
  if (loaded) {
    auto str = [&](GLenum e) {
      const GLubyte* s = d.gl.GetString(e);
      return s ? std::string(reinterpret_cast<const char*>(s)) : std::string();
    };
    d.info.vendor = str(GL_VENDOR);
    d.info.renderer = str(GL_RENDERER);
    d.info.version = str(GL_VERSION);
    d.gl.GetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &d.info.max_renderbuffer);
    d.info.software = d.info.renderer.find("llvmpipe") != std::string::npos ||
                      d.info.renderer.find("softpipe") != std::string::npos;
    d.info.platform = platform;
  }
  eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  eglDestroyContext(display, probe);
  if (!loaded) {
    tried += std::string(tried.empty() ? "" : "; ") + platform + ": no " + missing;
    return false;
  }
  d.display = display;
  return true;
}

Device make_device() {
  Device d;
  std::string tried;
  const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  auto get_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(eglGetProcAddress("eglGetPlatformDisplayEXT"));
  if (!client || !get_display) {
    d.status = Status::unavailable("no EGL display: libEGL has no client extensions (EGL_EXT_platform_base)");
    return d;
  }
  const char* env = std::getenv("TECM_EGL_DEVICE");
  const bool software_only = env && std::strcmp(env, "software") == 0;
  std::vector<EGLDeviceEXT> devices;
  auto query_devices = reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(eglGetProcAddress("eglQueryDevicesEXT"));
  auto device_string = reinterpret_cast<PFNEGLQUERYDEVICESTRINGEXTPROC>(eglGetProcAddress("eglQueryDeviceStringEXT"));
  if (has_extension(client, "EGL_EXT_platform_device") && query_devices && device_string) {
    EGLint n = 0;
    if (query_devices(0, nullptr, &n) && n > 0) {
      devices.resize(static_cast<std::size_t>(n));
      if (!query_devices(n, devices.data(), &n)) n = 0;
      devices.resize(static_cast<std::size_t>(n));
    }
  }
  auto is_software = [&](EGLDeviceEXT dev) {
    return has_extension(device_string(dev, EGL_EXTENSIONS), "EGL_MESA_device_software");
  };
  if (!software_only)
    for (EGLDeviceEXT dev : devices)
      if (!is_software(dev) && try_display(d, get_display(EGL_PLATFORM_DEVICE_EXT, dev, nullptr), "device", tried))
        return d;
  if (has_extension(client, "EGL_MESA_platform_surfaceless") &&
      try_display(d, get_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr), "surfaceless", tried))
    return d;
  for (EGLDeviceEXT dev : devices)
    if (is_software(dev) && try_display(d, get_display(EGL_PLATFORM_DEVICE_EXT, dev, nullptr), "device", tried))
      return d;
  d.status = Status::unavailable("no EGL display with OpenGL 4.5 core for --backend gpu (" +
                                 (tried.empty() ? std::string("libEGL offers neither EGL_EXT_platform_device nor "
                                                              "EGL_MESA_platform_surfaceless")
                                                : tried) +
                                 "); on Debian install libegl1 libegl-mesa0 libgl1-mesa-dri, or use --backend boost");
  return d;
}

Device& device() {
  static Device d = make_device();
  return d;
}

const char* kVertexShader = R"(#version 450 core
layout(location = 0) in vec4 a_seg;
layout(location = 1) in float a_reach;
layout(location = 2) in uint a_id;
uniform vec2 u_size;
flat out vec4 v_seg;
flat out uint v_id;
void main() {
  vec2 p = a_seg.xy, q = a_seg.zw;
  int k = gl_VertexID;
  float s = (k & 2) != 0 ? a_reach : -a_reach;
  vec2 c;
  if (p == q) {
    c = p + vec2((k & 1) != 0 ? a_reach : -a_reach, s);
  } else {
    vec2 e = normalize(q - p);
    c = ((k & 1) != 0 ? q : p) + vec2(-e.y, e.x) * s;
  }
  gl_Position = vec4(c / u_size * 2.0 - 1.0, 0.0, 1.0);
  v_seg = a_seg;
  v_id = a_id;
}
)";

// The distance function of each site, evaluated exactly per pixel (the cone
// of a point, the tent of a segment's interior over its perpendicular band),
// rather than tessellated: the depth test keeps the nearest site.
const char* kFragmentShader = R"(#version 450 core
flat in vec4 v_seg;
flat in uint v_id;
uniform float u_depth_scale;
layout(location = 0) out uint o_id;
void main() {
  vec2 x = gl_FragCoord.xy;
  vec2 p = v_seg.xy, q = v_seg.zw;
  float d;
  if (p == q) {
    d = distance(x, p);
  } else {
    vec2 e = q - p;
    float t = dot(x - p, e) / dot(e, e);
    if (t < 0.0 || t > 1.0) discard;
    d = abs(e.x * (x.y - p.y) - e.y * (x.x - p.x)) / length(e);
  }
  gl_FragDepth = clamp(d * u_depth_scale, 0.0, 1.0);
  o_id = v_id;
}
)";

class GlIdRenderer final : public IdRenderer {
 public:
  explicit GlIdRenderer(const GlApi& gl) : gl_(gl) {}
  ~GlIdRenderer() override {
    if (fbo_) gl_.DeleteFramebuffers(1, &fbo_);
    if (color_) gl_.DeleteRenderbuffers(1, &color_);
    if (depth_) gl_.DeleteRenderbuffers(1, &depth_);
    if (vbo_) gl_.DeleteBuffers(1, &vbo_);
    if (vao_) gl_.DeleteVertexArrays(1, &vao_);
    if (program_) gl_.DeleteProgram(program_);
  }

  Status init() {
    GLuint vs = 0, fs = 0;
    TECM_RETURN_IF_ERROR(compile(GL_VERTEX_SHADER, kVertexShader, vs));
    TECM_RETURN_IF_ERROR(compile(GL_FRAGMENT_SHADER, kFragmentShader, fs));
    program_ = gl_.CreateProgram();
    gl_.AttachShader(program_, vs);
    gl_.AttachShader(program_, fs);
    gl_.LinkProgram(program_);
    gl_.DeleteShader(vs);
    gl_.DeleteShader(fs);
    GLint ok = 0;
    gl_.GetProgramiv(program_, GL_LINK_STATUS, &ok);
    if (!ok) {
      char log[2048] = {};
      gl_.GetProgramInfoLog(program_, sizeof log, nullptr, log);
      return Status::internal(std::string("GPU backend: the shader program does not link: ") + log);
    }
    u_size_ = gl_.GetUniformLocation(program_, "u_size");
    u_depth_ = gl_.GetUniformLocation(program_, "u_depth_scale");
    gl_.GenVertexArrays(1, &vao_);
    gl_.BindVertexArray(vao_);
    gl_.GenBuffers(1, &vbo_);
    gl_.BindBuffer(GL_ARRAY_BUFFER, vbo_);
    constexpr GLsizei stride = sizeof(Site);
    gl_.VertexAttribPointer(0, 4, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(offsetof(Site, px)));
    gl_.VertexAttribPointer(1, 1, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(offsetof(Site, reach)));
    gl_.VertexAttribIPointer(2, 1, GL_UNSIGNED_INT, stride, reinterpret_cast<void*>(offsetof(Site, id)));
    for (GLuint a = 0; a < 3; ++a) {
      gl_.EnableVertexAttribArray(a);
      gl_.VertexAttribDivisor(a, 1);
    }
    return check("setting up the shader program");
  }

  Status resize(int width, int height) override {
    if (width == width_ && height == height_) return {};
    if (!fbo_) {
      gl_.GenFramebuffers(1, &fbo_);
      gl_.GenRenderbuffers(1, &color_);
      gl_.GenRenderbuffers(1, &depth_);
    }
    gl_.BindRenderbuffer(GL_RENDERBUFFER, color_);
    gl_.RenderbufferStorage(GL_RENDERBUFFER, GL_R32UI, width, height);
    gl_.BindRenderbuffer(GL_RENDERBUFFER, depth_);
    gl_.RenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT32F, width, height);
    gl_.BindFramebuffer(GL_FRAMEBUFFER, fbo_);
    gl_.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, color_);
    gl_.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth_);
    const GLenum status = gl_.CheckFramebufferStatus(GL_FRAMEBUFFER);
    if (status != GL_FRAMEBUFFER_COMPLETE) {
      width_ = height_ = 0;
      return Status::internal(
          fmt::format("GPU backend: a {} x {} R32UI framebuffer is not complete (status {})", width, height, status));
    }
    TECM_RETURN_IF_ERROR(check(fmt::format("allocating a {} x {} framebuffer", width, height)));
    width_ = width;
    height_ = height;
    return {};
  }

  Status clear() override {
    gl_.BindFramebuffer(GL_FRAMEBUFFER, fbo_);
    const GLenum attachment = GL_COLOR_ATTACHMENT0;
    gl_.DrawBuffers(1, &attachment);
    gl_.Viewport(0, 0, width_, height_);
    const GLuint zero[4] = {0, 0, 0, 0};
    const GLfloat far = 1.0f;
    gl_.ClearBufferuiv(GL_COLOR, 0, zero);
    gl_.ClearBufferfv(GL_DEPTH, 0, &far);
    return check("clearing the framebuffer");
  }

  Status draw(const std::vector<Site>& sites, float max_reach, double& seconds) override {
    const auto t0 = std::chrono::steady_clock::now();
    gl_.BindFramebuffer(GL_FRAMEBUFFER, fbo_);
    gl_.Viewport(0, 0, width_, height_);
    gl_.Enable(GL_DEPTH_TEST);
    gl_.DepthFunc(GL_LESS);
    gl_.UseProgram(program_);
    gl_.Uniform2f(u_size_, static_cast<float>(width_), static_cast<float>(height_));
    // Depth is distance over one scale for every pass, so passes compose.
    gl_.Uniform1f(u_depth_, 1.0f / (std::max(max_reach, 1.0f) * 1.001f));
    gl_.BindVertexArray(vao_);
    gl_.BindBuffer(GL_ARRAY_BUFFER, vbo_);
    // Batches keep the upload buffer small for a million sites.
    constexpr std::size_t kBatch = 1u << 18;
    for (std::size_t i = 0; i < sites.size(); i += kBatch) {
      const std::size_t n = std::min(kBatch, sites.size() - i);
      gl_.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(n * sizeof(Site)), sites.data() + i, GL_STREAM_DRAW);
      gl_.DrawArraysInstanced(GL_TRIANGLE_STRIP, 0, 4, static_cast<GLsizei>(n));
    }
    gl_.Finish();
    seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return check(fmt::format("drawing {} sites into {} x {} pixels", sites.size(), width_, height_));
  }

  Status read(std::vector<std::uint32_t>& ids, double& seconds) override {
    const auto t0 = std::chrono::steady_clock::now();
    ids.resize(static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_));
    gl_.BindFramebuffer(GL_FRAMEBUFFER, fbo_);
    gl_.ReadBuffer(GL_COLOR_ATTACHMENT0);
    gl_.PixelStorei(GL_PACK_ALIGNMENT, 4);
    gl_.ReadPixels(0, 0, width_, height_, GL_RED_INTEGER, GL_UNSIGNED_INT, ids.data());
    seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return check(fmt::format("reading back {} x {} ids", width_, height_));
  }

 private:
  Status compile(GLenum kind, const char* source, GLuint& out) {
    out = gl_.CreateShader(kind);
    gl_.ShaderSource(out, 1, &source, nullptr);
    gl_.CompileShader(out);
    GLint ok = 0;
    gl_.GetShaderiv(out, GL_COMPILE_STATUS, &ok);
    if (ok) return {};
    char log[2048] = {};
    gl_.GetShaderInfoLog(out, sizeof log, nullptr, log);
    return Status::internal(std::string("GPU backend: a shader does not compile: ") + log);
  }
  Status check(const std::string& what) {
    const GLenum e = gl_.GetError();
    if (e == GL_NO_ERROR) return {};
    if (e == GL_OUT_OF_MEMORY)
      return Status::unavailable("GPU backend: out of GPU memory " + what + "; use a smaller --gpu-resolution");
    return Status::internal(fmt::format("GPU backend: OpenGL error {} {}", e, what));
  }

  const GlApi& gl_;
  GLuint program_ = 0, vao_ = 0, vbo_ = 0, fbo_ = 0, color_ = 0, depth_ = 0;
  GLint u_size_ = -1, u_depth_ = -1;
  int width_ = 0, height_ = 0;
};

}  // namespace

Status gl_device(GlDeviceInfo* info) {
  Device& d = device();
  if (info) *info = d.info;
  return d.status;
}

std::atomic<std::int64_t> GlContext::alive_{0};
std::atomic<std::int64_t> GlContext::created_{0};

Status GlContext::create(std::unique_ptr<GlContext>& out) {
  Device& d = device();
  TECM_RETURN_IF_ERROR(d.status);
  eglBindAPI(EGL_OPENGL_API);
  EGLContext c = eglCreateContext(d.display, EGL_NO_CONFIG_KHR, EGL_NO_CONTEXT, kContextAttribs);
  if (c == EGL_NO_CONTEXT)
    return Status::unavailable("GPU backend: eglCreateContext failed (EGL error " + egl_error() + ")");
  std::unique_ptr<GlContext> g(new GlContext);
  g->context_ = c;
  ++alive_;
  ++created_;
  TECM_RETURN_IF_ERROR(g->bind());
  auto r = std::make_unique<GlIdRenderer>(d.gl);
  const Status s = r->init();
  g->renderer_ = std::move(r);
  if (!s.ok()) {
    g->release();
    return s;
  }
  out = std::move(g);
  return {};
}

GlContext::~GlContext() {
  Device& d = device();
  eglBindAPI(EGL_OPENGL_API);
  if (renderer_) {
    // GL objects are deleted with the context current.
    if (eglMakeCurrent(d.display, EGL_NO_SURFACE, EGL_NO_SURFACE, static_cast<EGLContext>(context_))) {
      renderer_.reset();
      eglMakeCurrent(d.display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    } else {
      renderer_.release();  // cannot bind: the context's objects go with it
    }
  }
  eglDestroyContext(d.display, static_cast<EGLContext>(context_));
  --alive_;
}

// The bound API is per thread, and eglMakeCurrent(EGL_NO_CONTEXT) releases
// only the context of the thread's bound API: a worker thread that never
// bound OpenGL would keep the context current while another thread takes it.
Status GlContext::bind() {
  eglBindAPI(EGL_OPENGL_API);
  if (!eglMakeCurrent(device().display, EGL_NO_SURFACE, EGL_NO_SURFACE, static_cast<EGLContext>(context_)))
    return Status::internal("GPU backend: eglMakeCurrent failed (EGL error " + egl_error() + ")");
  return {};
}

// eglReleaseThread too: libglvnd's per-thread state of a worker thread that
// exits with it still held is freed twice at thread exit (seen with TBB's
// workers on Debian 12's libglvnd 1.6 and Mesa 22.3).
void GlContext::release() {
  eglBindAPI(EGL_OPENGL_API);
  eglMakeCurrent(device().display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  eglReleaseThread();
}

ContextPool::~ContextPool() {
  std::lock_guard lock(mu_);
  free_.clear();
  const bool any = !all_.empty();
  all_.clear();
  if (any) eglReleaseThread();
}

ContextPool::Lease::~Lease() {
  if (!c_) return;
  c_->release();
  std::lock_guard lock(pool_->mu_);
  pool_->free_.push_back(c_);
}

Status ContextPool::acquire(std::unique_ptr<Lease>& out) {
  GlContext* c = nullptr;
  {
    std::lock_guard lock(mu_);
    if (!free_.empty()) {
      c = free_.back();
      free_.pop_back();
    }
  }
  if (!c) {
    std::unique_ptr<GlContext> fresh;
    TECM_RETURN_IF_ERROR(GlContext::create(fresh));
    c = fresh.get();
    std::lock_guard lock(mu_);
    all_.push_back(std::move(fresh));
  } else if (Status s = c->bind(); !s.ok()) {
    std::lock_guard lock(mu_);
    free_.push_back(c);
    return s;
  }
  out = std::make_unique<Lease>(this, c);
  return {};
}

std::size_t ContextPool::size() const {
  std::lock_guard lock(mu_);
  return all_.size();
}

}  // namespace tecm::gpu
