#pragma once
// The LED Tracker's drawings: a camera view with its overlays, and the top-down site map.
// They draw what the controller exposes and decide nothing.

#include <QWidget>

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

  protected:
    void paintEvent(QPaintEvent* event) override;

  private:
    LedTrackerController* controller_;
    Side side_;
};

class SiteMap : public QWidget {
    Q_OBJECT
  public:
    explicit SiteMap(LedTrackerController* controller, QWidget* parent = nullptr);
    QSize sizeHint() const override { return {360, 300}; }

  protected:
    void paintEvent(QPaintEvent* event) override;

  private:
    LedTrackerController* controller_;
};

}  // namespace rosa::led_tracker
