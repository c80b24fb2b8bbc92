#pragma once
// The fold animation as glTF 2.0 binary (guide.glb): the model in its patch colours (to
// the side, as a reference), and per patch a node whose mesh is the flat patch with one
// morph target (flat → folded onto its chart). One animation plays the patches in
// assembly order, one after another: a patch appears flat, lifted along its chart's mean
// normal (scale step 0 → 1), comes down (translation), then folds (morph weight 0 → 1).
// At the end every patch vertex is at its mesh position. Units: metres are glTF's, but
// the numbers are mm (a uniform scale the viewer frames anyway).
#include <string>

#include "core/flatten/flatten.hpp"
#include "core/guide/guide.hpp"

namespace coverit {

struct GltfGuideOptions {
  double seconds_per_patch = 2.0;  ///< animation time of one patch, s
  double descend_fraction = 0.4;   ///< part of it spent coming down before folding, 0..1
  bool include_model = true;       ///< the coloured model as a reference node
  /// The reference model is moved along +x by this × the model's x extent, unitless.
  double model_offset_fraction = 1.4;
};

/// The .glb file's bytes.
std::string write_guide_glb(const Mesh& m, const FlattenResult& r, const Guide& g, const GltfGuideOptions& o = {});

}  // namespace coverit
