// Cryptomatte IDs and manifests (Psyop's Cryptomatte specification v1.2.0).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "skel/skeleton.h"
#include "tracer/kernel/hash.h"

namespace tracer {

// The hash as the float stored in an ID channel: its exponent kept within
// [1, 254] so the float is never a denormal, infinity or NaN.
float crypto_id_float(uint32_t hash);

// The ID of a name: crypto_id_float(murmur3_32(name)).
float crypto_id(const std::string& name);

// The bits of an ID float (what the manifest writes as 8 hex digits).
uint32_t crypto_id_bits(float id);

// The metadata key of a Cryptomatte layer: the first 7 hex digits of the
// ID of its name.
std::string crypto_key(const std::string& layer_name);

// A JSON object mapping each distinct name to its ID's 8 hex digits.
std::string crypto_manifest(const std::vector<std::string>& names);

// The Cryptomatte name of the ground where it is visible.
constexpr const char* kCryptoGroundName = "ground";

// The Cryptomatte name of every joint, distinct from each other and from
// kCryptoGroundName: the joint's name where no other joint has it, else the
// name then "#" and the joint's index (file order, as jointId and --pose's
// "#N"). A name that is the ground's, or that already ends in "#" and
// digits, gets its index too, so no name can pose as another's.
std::vector<std::string> crypto_joint_names(const skel::Skeleton& skeleton);

// The limb of every joint, for the coarse matte: the Cryptomatte name of the
// joint that starts its chain (a root, or a child of a joint with several
// children).
std::vector<std::string> limb_names(const skel::Skeleton& skeleton);

}  // namespace tracer
