// Where the workstation's parts go on the framebuffer, the texture ids of the images it shows,
// and the overlay colours (the legend in the panel uses the same ones).
#pragma once
#include "app/ui/ui_types.h"
#include "core/image.h"

namespace lt {

inline constexpr int kProjectionTextureId = 1;
inline constexpr int kDrrWindowTextureId = 2;
inline constexpr int kIntensifiedTextureId = 3;
inline constexpr int kNccFirstTextureId = 4;
inline constexpr int kNccSecondTextureId = 5;

namespace palette {
inline constexpr ui::Color kMatchingWindow{0, 200, 255, 255};  // first search window (cyan)
inline constexpr ui::Color kTumorBox{255, 210, 0, 255};        // second search window (yellow)
inline constexpr ui::Color kTracked{255, 70, 200, 255};       // tracked centroid (magenta)
inline constexpr ui::Color kTruth{60, 230, 90, 255};          // ground truth (green)
inline constexpr ui::Color kMarkedMiss{255, 60, 60, 255};     // marked misses (red)
inline constexpr ui::Color kAutoMiss{255, 150, 0, 255};       // automatic misses (orange)
}  // namespace palette

// Where things go on a framebuffer of width x height at UI scale s.
struct WorkstationLayout {
    ui::Rect header, image_area, panel, plot_area;
    // Detector (c, r) pixel (c, r) covers [x0 + c*zoom, x0 + (c+1)*zoom) on screen.
    double x0 = 0, y0 = 0, zoom = 1;
    ui::Rect image_rect;  // the whole detector on screen

    static WorkstationLayout compute(int width, int height, int scale, int detector_cols, int detector_rows);
    ui::Rect to_screen(const RectI& det) const;
    void point_to_screen(double c, double r, int& x, int& y) const;  // pixel centre (c, r)
};

}  // namespace lt
