#pragma once
// The LED Tracker's drawings: a camera view with its overlays, and the top-down site map.
// They draw what the controller exposes and decide nothing.

#include <QFontMetrics>
#include <QPointF>
#include <QRectF>
#include <QString>
#include <QWidget>

#include <vector>

#include "rosa/led_tracker_control/controller.h"

namespace rosa::led_tracker {

using led_tracker_control::LedTrackerController;
using led_tracker_control::Side;

class CameraView : public QWidget {
    Q_OBJECT
  public:
    CameraView(LedTrackerController* controller, Side side, QWidget* parent = nullptr);
    QSize sizeHint() const override { return {420, 315}; }
    QSize minimumSizeHint() const override { return {240, 180}; }
    // The banner the last paint showed across the frame ("STALE: ...", "CAMERA LOST: ..."),
    // empty when the frame was live (tests).
    QString bannerText() const { return banner_; }

  protected:
    void paintEvent(QPaintEvent* event) override;

  private:
    LedTrackerController* controller_;
    Side side_;
    QString banner_;
};

// The map's stop labels: fixes closer than a label's size share one label ("1-6" for
// stops tracked again and again where the rover stands, "2, 5"), and the labels are moved
// off one another. `points`: each fix's stop number and its place on the map.
struct MapLabel {
    QString text;
    QPointF anchor;  // the fix it names (the first of its group)
    QRectF box;      // where the text goes
};
std::vector<MapLabel> layoutStopLabels(const std::vector<std::pair<int, QPointF>>& points,
                                       const QFontMetrics& metrics);

class SiteMap : public QWidget {
    Q_OBJECT
  public:
    explicit SiteMap(LedTrackerController* controller, QWidget* parent = nullptr);
    QSize sizeHint() const override { return {360, 300}; }
    // What the last paint showed (tests): the field of view's pan, and the labels.
    double drawnPanDeg() const { return drawnPanDeg_; }
    const std::vector<MapLabel>& drawnLabels() const { return drawnLabels_; }

  protected:
    void paintEvent(QPaintEvent* event) override;

  private:
    LedTrackerController* controller_;
    double drawnPanDeg_ = 0;
    std::vector<MapLabel> drawnLabels_;
};

}  // namespace rosa::led_tracker
