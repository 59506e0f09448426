// SPDX-License-Identifier: MIT
// RFC 4648 base64, for the buffers a .gltf file embeds as data URIs.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace sample_files {

/// The digits of `bytes`, padded with '=' to a multiple of four.
std::string base64_encode(const std::vector<unsigned char>& bytes);

/// Decodes `text` into `out`. Returns an empty string on success, else what is wrong and at
/// which character: a character outside the alphabet, a length not a multiple of four, padding
/// anywhere but at the end.
std::string base64_decode(std::string_view text, std::vector<unsigned char>& out);

}  // namespace sample_files
