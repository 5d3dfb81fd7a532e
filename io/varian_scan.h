// A Varian scan folder: `Scan.xml` with the projection frames under it (TrueBeam `.xim`,
// OBI `.hnd`, e.g. Acquisitions/<id>/Proj_00000.xim) and the air (flood) frames of
// Calibrations/Air-*/ (layout learnt from RTK's Varian readers and TIGRE's VarianDataLoader).
//
// Scan.xml <Scan><Acquisitions>, distances in mm:
//   TrueBeam: SAD, SID, optional ImagerSizeX/Y (pixels, checked), ImagerResX/Y (mm, used when a
//     frame has no PixelWidth/PixelHeight), ImagerLat (panel lateral shift, mm), Bowtie, FrameRate.
//   OBI: CalibratedSAD, CalibratedSID, CalibratedDetectorOffsetX/Y, FanType (HalfFan adds
//     DetectorPosLat to the lateral offset, as RTK does), optional FrameRate.
// Per frame: the kV source angle (.hnd dCTProjectionAngle; .xim KVSourceRtn, else GantryRtn + 90°)
// as written (angles that decrease and wrap stay so); .xim KVDetectorLat/Lng (cm) as the panel
// offset when present; the norm chamber (dCTNormChamber / KVNormChamber) against the air frame's.
// Mapping to our geometry as RTK's (io/rtk_geometry.h): offset = (offsetX, −offsetY), rows flipped.
// Refused by name: a missing Scan.xml, <Acquisitions> or required tag; no frames; .xim and .hnd
// mixed; frames of different sizes or pixel sizes; a couch that moves during the scan (more than
// 1 mm: our geometry has one isocentre); .xim frames without an air frame.
#pragma once
#include <string>

#include "core/geometry.h"

namespace lt {

// RTK's default I0 for OBI .hnd frames when the scan has no air frame (rtkVarianObiRawImageFilter).
inline constexpr double kHndDefaultAirCounts = 139000.0;

bool is_varian_scan_folder(const std::string& dir);
CbctGeometry read_varian_scan(const std::string& dir);

}  // namespace lt
