#pragma once

#include <cstdint>
#include <string>

namespace ella::testing {

/// A synthetic scene as an encoded image: sky over ground with a box of `box_bgr` colour at
/// (box_x, box_y). `format` is ".png" or ".jpg"; `noise_seed` != 0 adds mild pixel noise.
std::string MakeSceneImage(int width, int height, uint8_t box_b, uint8_t box_g, uint8_t box_r,
                           int box_x, int box_y, const std::string& format = ".png",
                           uint32_t noise_seed = 0);

}  // namespace ella::testing
