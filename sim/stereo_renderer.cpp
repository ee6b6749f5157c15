#include "sim/stereo_renderer.hpp"

#include <GL/osmesa.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <opencv2/core/utility.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "sim/mujoco_handles.hpp"

namespace twinbench {
namespace {

// Size of both camera images (px). MuJoCo 2.2.2 cameras carry no resolution, so the
// model's off-screen buffer must be at least this large (checked at construction).
constexpr int kWidth = 780;
constexpr int kHeight = 580;
constexpr double kPi = 3.14159265358979323846;
// The noise of each image is drawn in this many row stripes, each from its own stream, so
// that the stripes can be filled in parallel with results independent of the thread count.
constexpr int kNoiseStripes = 8;

// Geom groups shown for each background (models/twin.xml): 0 robot, 1 room, 2 table,
// 3 semi-cluttered objects, 4 extra clutter.
int NumVisibleGroups(Background background) {
  switch (background) {
    case Background::kNone:
      return 2;
    case Background::kSemiCluttered:
      return 4;
    case Background::kCluttered:
      return 5;
  }
  throw std::invalid_argument("RenderSettings.background: unknown value " +
                              std::to_string(static_cast<int>(background)));
}

void RequireNonNegative(double value, const char* name) {
  if (!(value >= 0.0) || !std::isfinite(value)) {
    throw std::invalid_argument(std::string("RenderSettings.") + name + " = " +
                                std::to_string(value) + ": expected a finite value >= 0");
  }
}

void ValidateSettings(const RenderSettings& s) {
  if (!(s.exposure_ms > 0.0) || !std::isfinite(s.exposure_ms)) {
    throw std::invalid_argument("RenderSettings.exposure_ms = " + std::to_string(s.exposure_ms) +
                                ": expected a finite value > 0");
  }
  RequireNonNegative(s.light_scale, "light_scale");
  RequireNonNegative(s.noise.read_sigma, "noise.read_sigma");
  RequireNonNegative(s.noise.shot_gain, "noise.shot_gain");
  NumVisibleGroups(s.background);
}

// SplitMix64 finaliser: decorrelates the per-camera noise streams derived from one seed.
std::uint64_t MixSeed(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

// Owner of MuJoCo's abstract scene.
struct SceneOwner {
  mjvScene scn;
  SceneOwner(const mjModel* m, int maxgeom) {
    mjv_defaultScene(&scn);
    mjv_makeScene(m, &scn, maxgeom);
  }
  ~SceneOwner() { mjv_freeScene(&scn); }
  SceneOwner(const SceneOwner&) = delete;
  SceneOwner& operator=(const SceneOwner&) = delete;
};

// Owner of MuJoCo's GL resources; needs the GL context current when made and freed.
struct RenderContextOwner {
  mjrContext con;
  explicit RenderContextOwner(const mjModel* m) {
    mjr_defaultContext(&con);
    mjr_makeContext(m, &con, mjFONTSCALE_50);
  }
  ~RenderContextOwner() { mjr_freeContext(&con); }
  RenderContextOwner(const RenderContextOwner&) = delete;
  RenderContextOwner& operator=(const RenderContextOwner&) = delete;
};

}  // namespace

// ---------------------------------------------------------------------------------------
// OsMesaContext
// ---------------------------------------------------------------------------------------
struct OsMesaContext::Impl {
  OSMesaContext ctx = nullptr;
  int width = 0, height = 0;
  std::vector<unsigned char> buffer;  // RGBA colour buffer of the default framebuffer
};

OsMesaContext::OsMesaContext(int width, int height) : impl_(std::make_unique<Impl>()) {
  if (width <= 0 || height <= 0) {
    throw std::invalid_argument("OsMesaContext: buffer size " + std::to_string(width) + "x" +
                                std::to_string(height) + " must be positive");
  }
  impl_->width = width;
  impl_->height = height;
  impl_->buffer.resize(static_cast<size_t>(width) * height * 4);
  impl_->ctx = OSMesaCreateContextExt(OSMESA_RGBA, 24, 8, 0, nullptr);
  if (!impl_->ctx) throw std::runtime_error("OSMesaCreateContextExt failed");
  try {
    MakeCurrent();
  } catch (...) {
    OSMesaDestroyContext(impl_->ctx);
    throw;
  }
}

OsMesaContext::~OsMesaContext() {
  if (OSMesaGetCurrentContext() == impl_->ctx) {
    OSMesaMakeCurrent(nullptr, nullptr, GL_UNSIGNED_BYTE, 0, 0);
  }
  OSMesaDestroyContext(impl_->ctx);
}

void OsMesaContext::MakeCurrent() {
  if (OSMesaGetCurrentContext() == impl_->ctx) return;
  if (!OSMesaMakeCurrent(impl_->ctx, impl_->buffer.data(), GL_UNSIGNED_BYTE, impl_->width,
                         impl_->height)) {
    throw std::runtime_error("OSMesaMakeCurrent failed for a " + std::to_string(impl_->width) +
                             "x" + std::to_string(impl_->height) + " buffer");
  }
}

// ---------------------------------------------------------------------------------------
// StereoRenderer
// ---------------------------------------------------------------------------------------
struct StereoRenderer::Impl {
  // Members in construction order: the GL context must outlive MuJoCo's render context.
  RenderSettings settings;
  std::array<int, 2> cam_ids;  // MuJoCo camera ids of "left", "right"
  double fovy_deg;
  int nbody, ngeom;  // of the model the scene was made for
  OsMesaContext gl;
  SceneOwner scene;
  RenderContextOwner render;
  mjvOption opt;
  mjvPerturb pert;
  double znear, zfar;  // clip planes (m)
  // Per-frame buffers, allocated once; rows bottom-up as mjr_readPixels writes them.
  cv::Mat raw_rgb, raw_depth, raw_seg;
  bool noisy = false;                            // camera noise drawn
  std::array<float, 256> signal_lut, sigma_lut;  // gained signal and noise sigma per level
  std::vector<int> seg_body;                     // segid -> body id
  std::vector<std::pair<double, int>> sort_keys;
  std::vector<mjvGeom> sorted_geoms;

  Impl(const mjModel* m, const RenderSettings& s)
      : settings(s),
        cam_ids{RequireId(m, mjOBJ_CAMERA, "left"), RequireId(m, mjOBJ_CAMERA, "right")},
        fovy_deg(m->cam_fovy[cam_ids[0]]),
        nbody(m->nbody),
        ngeom(m->ngeom),
        gl(kWidth, kHeight),
        scene(m, m->ngeom + 100),
        render(m) {
    if (m->cam_fovy[cam_ids[1]] != fovy_deg) {
      throw std::runtime_error(
          "cameras 'left' and 'right' differ in fovy (" + std::to_string(fovy_deg) + " vs " +
          std::to_string(m->cam_fovy[cam_ids[1]]) + " deg): expected identical cameras");
    }
    const mjrContext& con = render.con;
    if (con.offWidth < kWidth || con.offHeight < kHeight) {
      throw std::runtime_error(
          "the model's off-screen buffer is " + std::to_string(con.offWidth) + "x" +
          std::to_string(con.offHeight) + ", smaller than the " + std::to_string(kWidth) + "x" +
          std::to_string(kHeight) +
          " camera images (set <visual><global offwidth offheight/> in the MJCF)");
    }
    // Multisampling blends the segmentation colours at edges into other ids.
    if (settings.render_labels && con.offSamples > 0) {
      throw std::runtime_error("label images need <quality offsamples=\"0\"/>; the model has " +
                               std::to_string(con.offSamples));
    }
    mjr_setBuffer(mjFB_OFFSCREEN, &render.con);

    // Only the geoms of the background's groups: no sites, joints, frames or labels.
    mjv_defaultOption(&opt);
    mjv_defaultPerturb(&pert);
    opt.label = mjLABEL_NONE;
    opt.frame = mjFRAME_NONE;
    const int ngroups = NumVisibleGroups(settings.background);
    for (int g = 0; g < mjNGROUP; ++g) {
      opt.geomgroup[g] = g < ngroups;
      opt.sitegroup[g] = opt.jointgroup[g] = opt.tendongroup[g] = opt.actuatorgroup[g] = 0;
      opt.skingroup[g] = 0;
    }
    for (int f = 0; f < mjNVISFLAG; ++f) opt.flags[f] = 0;
    opt.flags[mjVIS_TEXTURE] = opt.flags[mjVIS_STATIC] = 1;
    scene.scn.flags[mjRND_SHADOW] = settings.shadows;
    scene.scn.flags[mjRND_SEGMENT] = scene.scn.flags[mjRND_IDCOLOR] = 0;

    znear = m->vis.map.znear * m->stat.extent;
    zfar = m->vis.map.zfar * m->stat.extent;

    raw_rgb.create(kHeight, kWidth, CV_8UC3);
    raw_depth.create(kHeight, kWidth, CV_32FC1);
    if (settings.render_labels) raw_seg.create(kHeight, kWidth, CV_8UC3);

    // Camera model per grey level v: signal = gain * v, variance = shot_gain * signal + read^2.
    const double gain = settings.exposure_ms / 30.0;
    const double read_var = settings.noise.read_sigma * settings.noise.read_sigma;
    for (int v = 0; v < 256; ++v) {
      const double signal = gain * v;
      signal_lut[v] = static_cast<float>(signal);
      sigma_lut[v] = static_cast<float>(std::sqrt(settings.noise.shot_gain * signal + read_var));
    }
    noisy = settings.noise.read_sigma > 0.0 || settings.noise.shot_gain > 0.0;
  }

  bool Noisy() const { return noisy; }

  // Draws the scene from camera `cam` into the off-screen buffer and reads RGB and depth;
  // a non-empty `region` is framed (Render).
  void RenderCamera(const mjModel* m, mjData* d, int cam, const cv::Rect& region) {
    mjvCamera camera;
    mjv_defaultCamera(&camera);
    camera.type = mjCAMERA_FIXED;
    camera.fixedcamid = cam_ids[cam];
    const int full_before = d->warning[mjWARN_VGEOMFULL].number;
    mjv_updateScene(m, d, &opt, &pert, &camera, mjCAT_STATIC | mjCAT_DYNAMIC, &scene.scn);
    if (d->warning[mjWARN_VGEOMFULL].number != full_before) {
      throw std::runtime_error("the MuJoCo scene is full (" + std::to_string(scene.scn.maxgeom) +
                               " geoms)");
    }
    // Scale the scene's copy of the lights; the model keeps its own.
    const float k = static_cast<float>(settings.light_scale);
    for (int i = 0; i < scene.scn.nlight; ++i) {
      for (int c = 0; c < 3; ++c) {
        scene.scn.lights[i].diffuse[c] *= k;
        scene.scn.lights[i].specular[c] *= k;
      }
    }
    SortFrontToBack(d->cam_xpos + 3 * cam_ids[cam]);
    if (!region.empty() && region != cv::Rect(0, 0, kWidth, kHeight)) FrameRegion(d, cam, region);
    const mjrRect viewport = {0, 0, kWidth, kHeight};
    mjr_render(viewport, &scene.scn, &render.con);
    mjr_readPixels(raw_rgb.data, raw_depth.ptr<float>(), viewport, &render.con);
  }

  // Four thin boxes at 1.5 znear in front of camera `cam`, covering the image outside
  // `region` grown by kFrameGap px, put first in the scene's (sorted) geoms: drawn first,
  // they fail every later fragment there in the depth test. Pixel centres are at integer
  // (u, v), v down; the camera looks along its -z with y up (MuJoCo's convention).
  void FrameRegion(const mjData* d, int cam, const cv::Rect& region) {
    mjvScene& scn = scene.scn;
    if (scn.ngeom + 4 > scn.maxgeom) {
      throw std::runtime_error("the MuJoCo scene has no room for the region's frame (" +
                               std::to_string(scn.maxgeom) + " geoms)");
    }
    constexpr double kFrameGap = 2.0;  // px left rendered around the region
    const double f = (kHeight / 2.0) / std::tan(fovy_deg * kPi / 360.0);
    const double cx = kWidth / 2.0 - 0.5, cy = kHeight / 2.0 - 0.5;
    const double z0 = 1.5 * znear;
    const mjtNum* p_cam = d->cam_xpos + 3 * cam_ids[cam];
    const mjtNum* R = d->cam_xmat + 9 * cam_ids[cam];  // row-major, columns the camera's axes
    const double u_lo = region.x - 0.5 - kFrameGap,
                 u_hi = region.x + region.width - 0.5 + kFrameGap;
    const double v_lo = region.y - 0.5 - kFrameGap,
                 v_hi = region.y + region.height - 0.5 + kFrameGap;
    const double u_out0 = -kWidth, u_out1 = 2.0 * kWidth, v_out0 = -kHeight, v_out1 = 2.0 * kHeight;
    const float grey[4] = {0.5f, 0.5f, 0.5f, 1.0f};
    auto add = [&](double u0, double u1, double v0, double v1) {
      if (!(u1 > u0) || !(v1 > v0)) return;
      const double x0 = (u0 - cx) / f * z0, x1 = (u1 - cx) / f * z0;
      const double y0 = -(v1 - cy) / f * z0, y1 = -(v0 - cy) / f * z0;
      const mjtNum c[3] = {0.5 * (x0 + x1), 0.5 * (y0 + y1), -z0};
      const mjtNum size[3] = {0.5 * (x1 - x0), 0.5 * (y1 - y0), 1e-3 * z0};
      mjtNum pos[3];
      for (int i = 0; i < 3; ++i)
        pos[i] = p_cam[i] + R[3 * i] * c[0] + R[3 * i + 1] * c[1] + R[3 * i + 2] * c[2];
      mjv_initGeom(&scn.geoms[scn.ngeom], mjGEOM_BOX, size, pos, R, grey);
      scn.geoms[scn.ngeom].segid = -1;  // not in the label pass
      std::rotate(scn.geoms, scn.geoms + scn.ngeom, scn.geoms + scn.ngeom + 1);
      ++scn.ngeom;
    };
    add(u_out0, u_out1, v_out0, v_lo);  // above
    add(u_out0, u_out1, v_hi, v_out1);  // below
    add(u_out0, u_lo, v_lo, v_hi);      // left
    add(u_hi, u_out1, v_lo, v_hi);      // right
  }

  // Orders the scene's geoms by distance of their centres from the camera, planes last, so
  // that the depth test rejects hidden fragments before shading: ~15% faster on llvmpipe.
  // Each geom keeps its segid, so the label pass is unaffected.
  void SortFrontToBack(const mjtNum* p_world_cam) {
    mjvScene& scn = scene.scn;
    sort_keys.resize(scn.ngeom);
    for (int i = 0; i < scn.ngeom; ++i) {
      const mjvGeom& g = scn.geoms[i];
      double dist = 0.0;
      for (int k = 0; k < 3; ++k) dist += (g.pos[k] - p_world_cam[k]) * (g.pos[k] - p_world_cam[k]);
      sort_keys[i] = {g.type == mjGEOM_PLANE ? mjMAXVAL : dist, i};
    }
    std::stable_sort(sort_keys.begin(), sort_keys.end(),
                     [](const auto& a, const auto& b) { return a.first < b.first; });
    sorted_geoms.resize(scn.ngeom);
    for (int i = 0; i < scn.ngeom; ++i) sorted_geoms[i] = scn.geoms[sort_keys[i].second];
    std::copy(sorted_geoms.begin(), sorted_geoms.end(), scn.geoms);
  }

  // Second pass with the scene of the last RenderCamera: segid + 1 encoded as 24-bit RGB.
  void RenderLabels(const mjModel* m, cv::Mat& labels) {
    mjvScene& scn = scene.scn;
    seg_body.assign(scn.ngeom, -1);
    for (int i = 0; i < scn.ngeom; ++i) {
      const mjvGeom& g = scn.geoms[i];
      if (g.segid >= 0 && g.segid < scn.ngeom && g.objtype == mjOBJ_GEOM && g.objid >= 0 &&
          g.objid < m->ngeom) {
        seg_body[g.segid] = m->geom_bodyid[g.objid];
      }
    }
    std::array<mjtByte, mjNRNDFLAG> saved;
    std::memcpy(saved.data(), scn.flags, sizeof(scn.flags));
    scn.flags[mjRND_SEGMENT] = scn.flags[mjRND_IDCOLOR] = 1;
    scn.flags[mjRND_SHADOW] = scn.flags[mjRND_REFLECTION] = scn.flags[mjRND_SKYBOX] = 0;
    scn.flags[mjRND_FOG] = scn.flags[mjRND_HAZE] = 0;
    const mjrRect viewport = {0, 0, kWidth, kHeight};
    mjr_render(viewport, &scn, &render.con);
    std::memcpy(scn.flags, saved.data(), sizeof(scn.flags));
    mjr_readPixels(raw_seg.data, nullptr, viewport, &render.con);

    labels.create(kHeight, kWidth, CV_32SC1);
    const int nseg = static_cast<int>(seg_body.size());
    for (int r = 0; r < kHeight; ++r) {
      const unsigned char* src = raw_seg.ptr<unsigned char>(kHeight - 1 - r);
      int* dst = labels.ptr<int>(r);
      for (int c = 0; c < kWidth; ++c, src += 3) {
        const int segid = (src[0] | (src[1] << 8) | (src[2] << 16)) - 1;
        if (segid >= nseg) {
          throw std::runtime_error("segmentation colour decodes to segid " + std::to_string(segid) +
                                   " but the scene has " + std::to_string(nseg) + " geoms");
        }
        dst[c] = segid < 0 ? -1 : seg_body[segid];
      }
    }
  }

  // Flips the depth buffer to top-down rows and converts it to z along the optical axis.
  void ConvertDepth(cv::Mat& depth) const {
    depth.create(kHeight, kWidth, CV_32FC1);
    const double k = 1.0 - znear / zfar;
    for (int r = 0; r < kHeight; ++r) {
      const float* src = raw_depth.ptr<float>(kHeight - 1 - r);
      float* dst = depth.ptr<float>(r);
      for (int c = 0; c < kWidth; ++c) {
        dst[c] = static_cast<float>(znear / (1.0 - src[c] * k));
      }
    }
  }

  // Exposure gain and noise on the raw render, flipped to top-down rows.
  void ConvertRgb(std::uint64_t seed, cv::Mat& rgb) {
    rgb.create(kHeight, kWidth, CV_8UC3);
    const int n = kWidth * 3;
    if (!Noisy()) {
      std::array<unsigned char, 256> lut;
      for (int v = 0; v < 256; ++v) lut[v] = cv::saturate_cast<unsigned char>(signal_lut[v]);
      for (int r = 0; r < kHeight; ++r) {
        const unsigned char* src = raw_rgb.ptr<unsigned char>(kHeight - 1 - r);
        unsigned char* dst = rgb.ptr<unsigned char>(r);
        for (int c = 0; c < n; ++c) dst[c] = lut[src[c]];
      }
      return;
    }
    cv::parallel_for_(cv::Range(0, kNoiseStripes), [&](const cv::Range& stripes) {
      // One row of draws at a time: the stripe's generator gives the same sequence row by
      // row as for the whole stripe at once, from a buffer that stays in cache.
      std::vector<float> draws(n);
      cv::Mat z_row(1, n, CV_32FC1, draws.data());
      for (int k = stripes.start; k < stripes.end; ++k) {
        const int r0 = k * kHeight / kNoiseStripes, r1 = (k + 1) * kHeight / kNoiseStripes;
        cv::RNG rng(MixSeed(seed + static_cast<std::uint64_t>(k)));
        for (int r = r0; r < r1; ++r) {
          rng.fill(z_row, cv::RNG::NORMAL, 0.0, 1.0);
          const unsigned char* src = raw_rgb.ptr<unsigned char>(kHeight - 1 - r);
          const float* z = draws.data();
          unsigned char* dst = rgb.ptr<unsigned char>(r);
          for (int c = 0; c < n; ++c) {
            dst[c] =
                cv::saturate_cast<unsigned char>(signal_lut[src[c]] + sigma_lut[src[c]] * z[c]);
          }
        }
      }
    });
  }
};

StereoRenderer::StereoRenderer(const mjModel* model, const RenderSettings& settings) {
  if (!model) throw std::invalid_argument("StereoRenderer: model is null");
  ValidateSettings(settings);
  impl_ = std::make_unique<Impl>(model, settings);
}

StereoRenderer::~StereoRenderer() {
  // MuJoCo's GL resources are freed with our context current.
  impl_->gl.MakeCurrent();
}

StereoFrame StereoRenderer::Render(const mjModel* model, mjData* data, std::uint64_t noise_seed,
                                   const cv::Rect& region) {
  if (!model || !data) throw std::invalid_argument("StereoRenderer::Render: model or data is null");
  if (!region.empty() && (region & cv::Rect(0, 0, kWidth, kHeight)) != region) {
    throw std::invalid_argument("StereoRenderer::Render: the region " + std::to_string(region.x) +
                                "," + std::to_string(region.y) + " " +
                                std::to_string(region.width) + "x" + std::to_string(region.height) +
                                " is not inside the " + std::to_string(kWidth) + "x" +
                                std::to_string(kHeight) + " image");
  }
  if (model->nbody != impl_->nbody || model->ngeom != impl_->ngeom) {
    throw std::invalid_argument(
        "StereoRenderer::Render: the model has " + std::to_string(model->nbody) + " bodies and " +
        std::to_string(model->ngeom) + " geoms, but the renderer was made for " +
        std::to_string(impl_->nbody) + " and " + std::to_string(impl_->ngeom));
  }
  Impl& s = *impl_;
  s.gl.MakeCurrent();
  mjr_setBuffer(mjFB_OFFSCREEN, &s.render.con);

  StereoFrame frame;
  cv::Mat* rgb[2] = {&frame.left_rgb, &frame.right_rgb};
  cv::Mat* depth[2] = {&frame.left_depth, &frame.right_depth};
  cv::Mat* labels[2] = {&frame.left_labels, &frame.right_labels};
  for (int cam = 0; cam < 2; ++cam) {
    s.RenderCamera(model, data, cam, region);
    s.ConvertDepth(*depth[cam]);
    s.ConvertRgb(MixSeed(MixSeed(noise_seed) + static_cast<std::uint64_t>(cam)), *rgb[cam]);
    if (s.settings.render_labels) s.RenderLabels(model, *labels[cam]);
  }
  return frame;
}

namespace {

// MuJoCo has square pixels, so fx = fy = (H/2) / tan(fovy/2) = 732.5 px for the twin; the
// thesis's calibrated fy = 732.2 px cannot be reproduced. Pixel centres are at integer
// coordinates: the principal point of a symmetric frustum is at (W/2 - 0.5, H/2 - 0.5).
CameraIntrinsics IntrinsicsForFovy(double fovy_deg) {
  CameraIntrinsics k;
  k.width = kWidth;
  k.height = kHeight;
  k.fx = k.fy = (kHeight / 2.0) / std::tan(fovy_deg * kPi / 360.0);
  k.cx = kWidth / 2.0 - 0.5;
  k.cy = kHeight / 2.0 - 0.5;
  return k;
}

}  // namespace

CameraIntrinsics StereoIntrinsicsOf(const mjModel* model) {
  return IntrinsicsForFovy(model->cam_fovy[RequireId(model, mjOBJ_CAMERA, "left")]);
}

CameraIntrinsics StereoRenderer::intrinsics() const { return IntrinsicsForFovy(impl_->fovy_deg); }

RenderSettings RenderSettingsFor(const Scenario& s) {
  RenderSettings r;
  r.background = s.environment.background;
  r.exposure_ms = s.environment.exposure_ms;
  r.light_scale = s.environment.light_scale;
  r.shadows = s.environment.shadows;
  r.noise = s.camera_noise;
  return r;
}

}  // namespace twinbench
