#pragma once
// The bench's random streams, by name. Every random draw comes from a std::mt19937 seeded
// with (scenario seed, stream tag, index): a campaign pose's draws depend on its index only,
// so results do not depend on the thread count, on resuming, or on which poses a run
// processes. The tags are the values the streams have always had; changing one changes
// every result drawn from it.

#include <cstdint>
#include <random>

namespace twinbench {

enum class RandomStream : unsigned {
  kCampaignPose = 0xca3u,          ///< a random campaign pose: where the hand goes, the IK's start
  kPayload = 0x10adu,              ///< a campaign pose's payload
  kTrackerPose = 0x7ac4u,          ///< the tracker's frames at a campaign pose
  kTrackerCalibration = 0x7a3c1u,  ///< campaign's and tracker-calib's target calibration
  kTrackerErrorsCalibration = 0x7a3c2u,  ///< tracker-errors' target calibration
  kDesignCandidate = 0xde51u,            ///< a pose design candidate
  kDesignPayload = 0xde5au,              ///< a design candidate's payload
  kTrackerLog = 0x7a109u,                ///< tracker-log's configurations, noise and payloads
};

/// The generator of stream `s` for (seed, index).
inline std::mt19937 StreamRng(unsigned seed, RandomStream s, unsigned index) {
  std::seed_seq seq{seed, static_cast<unsigned>(s), index};
  return std::mt19937(seq);
}

/// The generator of stream `s` for a seed alone (a calibration run).
inline std::mt19937 StreamRng(unsigned seed, RandomStream s) {
  std::seed_seq seq{seed, static_cast<unsigned>(s)};
  return std::mt19937(seq);
}

/// The streams of one scenario pose (or one off-scenario pose's stream), seeded (seed, pose,
/// tag): the IK's null-space start and the sensor noise of its hold.
enum class PoseStream : unsigned {
  kIk = 0x1c0ffeeu,           ///< CommandedConfiguration's IK
  kScenarioPoseHold = 2u,     ///< HandViewRenderer::Render, render
  kOffScenarioPoseHold = 3u,  ///< HandViewRenderer::RenderPose
};

inline std::mt19937 PoseStreamRng(unsigned seed, unsigned pose, PoseStream s) {
  std::seed_seq seq{seed, pose, static_cast<unsigned>(s)};
  return std::mt19937(seq);
}

/// The IK null-space stream of a campaign pose's commanded configuration
/// (HandViewRenderer::RenderPose): the pose index for a random pose, this offset plus the
/// candidate for a designed one, so that the two never share a stream.
inline constexpr unsigned kDesignIkStreamOffset = 0x40000000u;

/// The camera noise seed of frame `frame` of campaign pose `pose`.
inline std::uint64_t CampaignNoiseSeed(int pose, int frame) {
  return 100 + static_cast<std::uint64_t>(pose) + 100000ull * static_cast<std::uint64_t>(frame);
}

}  // namespace twinbench
