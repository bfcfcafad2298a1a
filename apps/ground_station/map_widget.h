#pragma once
// Top-down map: the tether circle around the lander, the rover's track, the rover with
// its heading, and the target of modes 6 and 7. Global frame, X right, Y up, millimetres.

#include <QWidget>

#include "rosa/ground_station_control/controller.h"

namespace rosa::ground_station {

class MapWidget : public QWidget {
    Q_OBJECT
  public:
    explicit MapWidget(const Controller& controller, QWidget* parent = nullptr);
    // Fit the whole tether circle (true) or the track, rover and target (false).
    void setWholeTether(bool whole);
    bool wholeTether() const { return wholeTether_; }
    QSize sizeHint() const override { return {560, 560}; }

  protected:
    void paintEvent(QPaintEvent* event) override;

  private:
    const Controller& controller_;
    bool wholeTether_ = false;
};

}  // namespace rosa::ground_station
