// Headless OpenGL 4.5 core through EGL, for the GPU backend: no window
// system, no display server.  The EGL display is chosen once per process:
//
//  1. EGL_EXT_platform_device: a device that is not Mesa's software one (an
//     NVIDIA or other real GPU), if there is one;
//  2. EGL_MESA_platform_surfaceless (Mesa: llvmpipe without a GPU);
//  3. the software device through EGL_EXT_platform_device.
//
// TECM_EGL_DEVICE=software skips step 1 (for comparing a GPU with llvmpipe).
// Contexts render only into framebuffer objects, so they need no surface.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "tiled_ecm/src/status.h"

namespace tecm::gpu {

/// What the EGL display is, for messages and benchmarks.
struct GlDeviceInfo {
  std::string platform;  ///< "device", "surfaceless"
  std::string vendor, renderer, version;
  int max_renderbuffer = 0;  ///< GL_MAX_RENDERBUFFER_SIZE
  bool software = false;     ///< Mesa's llvmpipe / softpipe
};

/// The process's EGL display and GL 4.5 core support: created on the first
/// call, never torn down (drivers dislike eglTerminate racing thread exit).
/// Fails with Status::unavailable and the reason when there is none.
Status gl_device(GlDeviceInfo* info = nullptr);

class IdRenderer;

/// One GL context with its program, buffers and framebuffer, used by one
/// thread at a time.  Lives in a ContextPool.
class GlContext {
 public:
  ~GlContext();
  GlContext(const GlContext&) = delete;
  GlContext& operator=(const GlContext&) = delete;

  /// Makes the context current on the calling thread / releases it.
  Status bind();
  void release();

  /// The renderer on this context (created with it).
  IdRenderer& renderer() { return *renderer_; }

  /// Contexts alive in the process (created and not yet destroyed).
  static std::int64_t alive() { return alive_.load(); }
  /// Contexts ever created in the process.
  static std::int64_t created() { return created_.load(); }

 private:
  friend class ContextPool;
  GlContext() = default;
  static Status create(std::unique_ptr<GlContext>& out);

  void* context_ = nullptr;  // EGLContext
  std::unique_ptr<IdRenderer> renderer_;
  static std::atomic<std::int64_t> alive_, created_;
};

/// Contexts shared by the worker threads of one backend: a thread takes a
/// free one (creating it the first time there is none) and gives it back
/// after its tile, so there are never more contexts than threads that ran
/// at once, each created once and reused for every later tile.
class ContextPool {
 public:
  ContextPool() = default;
  ~ContextPool();

  class Lease {
   public:
    Lease(ContextPool* pool, GlContext* c) : pool_(pool), c_(c) {}
    Lease(Lease&& o) noexcept : pool_(o.pool_), c_(o.c_) { o.c_ = nullptr; }
    Lease(const Lease&) = delete;
    ~Lease();
    GlContext* operator->() const { return c_; }
    GlContext& operator*() const { return *c_; }

   private:
    ContextPool* pool_;
    GlContext* c_;
  };

  /// A current context for the calling thread, or the reason there is none.
  Status acquire(std::unique_ptr<Lease>& out);
  std::size_t size() const;

 private:
  mutable std::mutex mu_;
  std::vector<std::unique_ptr<GlContext>> all_;
  std::vector<GlContext*> free_;
};

/// Renders the distance functions of sites into an R32UI id buffer with a
/// 32-bit float depth buffer, and reads the ids back.  Coordinates are in
/// pixels of the framebuffer (pixel (i, j) has its centre at (i + 0.5, j + 0.5)).
class IdRenderer {
 public:
  struct Site {
    float px, py, qx, qy;  ///< a point (p == q) or a segment p -> q
    float reach;           ///< how far from the site it is drawn (pixels)
    std::uint32_t id;      ///< written where the site is nearest; 0 is "nothing"
  };
  virtual ~IdRenderer() = default;
  /// Sizes the framebuffer (kept between calls when it is large enough).
  virtual Status resize(int width, int height) = 0;
  /// Clears to id 0 and the farthest depth.
  virtual Status clear() = 0;
  /// Draws the sites over what is there (the depth test keeps the nearest).
  /// Returns the seconds it took, to the end of drawing.
  virtual Status draw(const std::vector<Site>& sites, float max_reach, double& seconds) = 0;
  /// Reads the width x height ids back (row-major from the bottom row).
  virtual Status read(std::vector<std::uint32_t>& ids, double& seconds) = 0;
};

}  // namespace tecm::gpu
