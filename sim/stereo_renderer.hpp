#pragma once
// Off-screen stereo rendering of the twin with OSMesa: left and right RGB, metric depth and
// a per-pixel body label image, with exposure and seeded camera noise.

#include <mujoco/mujoco.h>

#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>

#include "core/perception/camera.hpp"
#include "sim/scenario.hpp"

namespace twinbench {

/// Pinhole intrinsics of both (identical, rectified) cameras, in pixels. MuJoCo has square
/// pixels: fx = fy (models/README.md).
using CameraIntrinsics = PinholeCamera;

/// The intrinsics of the model's cameras "left" and "right" at the rendered image size, from
/// their vertical field of view (what StereoRenderer::intrinsics gives, without a GL
/// context). Throws std::runtime_error when the model has no camera "left".
CameraIntrinsics StereoIntrinsicsOf(const mjModel* model);

struct RenderSettings {
  Background background = Background::kSemiCluttered;
  double exposure_ms = 30.0;  ///< gain = exposure_ms / 30, applied before noise and clipping
  double light_scale = 1.0;
  bool shadows = true;
  CameraNoiseConfig noise;
  bool render_labels = true;  ///< one extra segmentation pass per camera
};

/// The render settings a scenario asks for (environment and camera noise).
RenderSettings RenderSettingsFor(const Scenario& scenario);

struct StereoFrame {
  cv::Mat left_rgb, right_rgb;        ///< CV_8UC3, RGB channel order, row 0 at the top
  cv::Mat left_depth, right_depth;    ///< CV_32FC1, z along the optical axis (m)
  cv::Mat left_labels, right_labels;  ///< CV_32SC1, MuJoCo body id, -1 where no geom
};

/// One OSMesa context with its own colour buffer, current on the calling thread while the
/// object lives. Not copyable; one per rendering thread.
class OsMesaContext {
 public:
  OsMesaContext(int width, int height);
  ~OsMesaContext();
  OsMesaContext(const OsMesaContext&) = delete;
  OsMesaContext& operator=(const OsMesaContext&) = delete;
  void MakeCurrent();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

class StereoRenderer {
 public:
  /// Creates the GL context and MuJoCo's render context for `model`, whose cameras named
  /// "left" and "right" are used. Throws std::runtime_error when they are missing or the
  /// model's off-screen buffer is smaller than the camera images, or when labels are asked
  /// for and the model has multisampling (offsamples > 0); std::invalid_argument on
  /// negative or non-finite settings. light_scale applies to every light, the headlight too.
  StereoRenderer(const mjModel* model, const RenderSettings& settings);
  ~StereoRenderer();
  StereoRenderer(const StereoRenderer&) = delete;
  StereoRenderer& operator=(const StereoRenderer&) = delete;

  /// Renders the state in `data` (positions already computed, e.g. by mj_forward).
  /// The same noise_seed gives byte-identical images.
  ///
  /// `region` (pixels, both cameras; empty: the whole image) is what the caller will read:
  /// everything else is covered by a flat frame just beyond the near clip plane, so that the
  /// depth test rejects the scene's fragments there before shading (~10 ms of CPU less per
  /// pair on llvmpipe for a quarter of the image). Inside the region, and 2 px around it, the
  /// images and depth are those of the whole image's render byte for byte (the same scene,
  /// projection and noise draws); outside they show the frame (grey, depth ~1.5 znear).
  /// Labels are rendered whole (the frame is not in the label pass). Throws
  /// std::invalid_argument when the region is not inside the image.
  StereoFrame Render(const mjModel* model, mjData* data, std::uint64_t noise_seed,
                     const cv::Rect& region = cv::Rect());

  CameraIntrinsics intrinsics() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace twinbench
