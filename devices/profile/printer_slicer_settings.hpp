#pragma once
// The slice a printer profile and one of its materials ask for: PrinterProfile +
// PrinterMaterial (devices/profile/printer_profile.hpp) → SlicerSettings
// (core/print/slicer.hpp). Pure mapping; validate(SlicerSettings) still applies.
#include <string_view>

#include "core/print/slicer.hpp"
#include "devices/profile/printer_profile.hpp"

namespace coverit::devices {

/// Bed, nozzle, filament, flavour, start/end G-code from the printer; layer heights,
/// walls, infill, temperatures, fan and speeds from the material. Relative extrusion is
/// chosen when the start G-code switches to it (M83), so that the engine's E values
/// agree with the printer's mode. Throws UserError (naming the profile file) when the
/// flavour or the infill pattern is one the engine does not know.
SlicerSettings slicer_settings(const PrinterProfile& printer, const PrinterMaterial& material);

/// The material called `name` of the printer (UserError listing the known ones if none).
const PrinterMaterial& printer_material(const PrinterProfile& printer, std::string_view name);

}  // namespace coverit::devices
