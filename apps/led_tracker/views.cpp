#include "views.h"

#include <QImage>
#include <QPainter>
#include <QPainterPath>
#include <QTimer>

#include <algorithm>
#include <cmath>
#include <map>

namespace rosa::led_tracker {

namespace {

QColor ledColour(rosa::Led led) {
    switch (led) {
        case rosa::Led::Rear:
            return {255, 140, 40};
        case rosa::Led::Middle:
            return {60, 220, 90};
        case rosa::Led::Front:
            return {80, 170, 255};
    }
    return Qt::white;
}

}  // namespace

CameraView::CameraView(LedTrackerController* controller, Side side, QWidget* parent)
    : QWidget(parent), controller_(controller), side_(side) {
    setAttribute(Qt::WA_OpaquePaintEvent);
    connect(controller, &LedTrackerController::frameChanged, this, [this](Side s) {
        if (s == side_)
            update();
    });
    connect(controller, &LedTrackerController::camerasChanged, this,
            QOverload<>::of(&QWidget::update));
    // The banner's age goes on counting while no frame comes.
    auto* tick = new QTimer(this);
    connect(tick, &QTimer::timeout, this, QOverload<>::of(&QWidget::update));
    tick->start(500);
}

void CameraView::paintEvent(QPaintEvent*) {
    QPainter p(this);
    p.fillRect(rect(), QColor(24, 26, 30));
    const auto view = controller_->view(side_);
    const QString name = side_ == Side::Left ? tr("Left camera") : tr("Right camera");
    const QString problem = controller_->cameraProblem(side_);
    const led_tracker_control::SourceStatus status = controller_->cameraStatus(side_);
    banner_.clear();
    if (view.image.empty()) {
        p.setPen(QColor(170, 170, 170));
        p.drawText(rect(), Qt::AlignCenter,
                   name + "\n" +
                       (problem.isEmpty()
                            ? (controller_->cameraConnected(side_) ? tr("waiting for a frame")
                                                                   : tr("not connected"))
                            : problem));
        return;
    }
    const cv::Mat& m = view.image;
    const QImage image(m.data, m.cols, m.rows, static_cast<int>(m.step), QImage::Format_Grayscale8);
    const double scale = std::min(width() / double(m.cols), height() / double(m.rows));
    const QRectF target((width() - m.cols * scale) / 2, (height() - m.rows * scale) / 2,
                        m.cols * scale, m.rows * scale);
    p.setRenderHint(QPainter::SmoothPixmapTransform);
    p.drawImage(target, image);
    const auto toView = [&](cv::Point2d px) {
        return QPointF(target.left() + px.x * scale, target.top() + px.y * scale);
    };
    p.setRenderHint(QPainter::Antialiasing);
    // The safe zone the tracker holds the middle LED in.
    const cv::Rect zone = controller_->safeZone();
    p.setPen(QPen(QColor(255, 220, 0, 200), 1.5, Qt::DashLine));
    p.setBrush(Qt::NoBrush);
    p.drawRect(QRectF(toView({double(zone.x), double(zone.y)}),
                      toView({double(zone.x + zone.width), double(zone.y + zone.height)})));
    // The epipolar line of the left detection: where the right camera must see it.
    if (!view.epipolar.empty()) {
        QPainterPath path;
        path.moveTo(toView(view.epipolar.front()));
        for (const auto& q : view.epipolar)
            path.lineTo(toView(q));
        p.setPen(QPen(QColor(255, 80, 200, 200), 1.2));
        p.drawPath(path);
    }
    QFont small = font();
    small.setPointSizeF(font().pointSizeF() * 0.85);
    p.setFont(small);
    // Each LED: a marker at its centroid, and its name and centroid in a legend (the three
    // LEDs lie a few pixels apart at range: labels beside them would overlap).
    const double line = p.fontMetrics().height() + 2;
    double legendY = target.top() + p.fontMetrics().height() + 12;
    if (view.overlayStop > 0 && !view.seen.empty()) {  // which fix the rings are of
        const QString title = tr("LEDs of stop %1").arg(view.overlayStop);
        const QRectF box(target.left() + 6, legendY, p.fontMetrics().horizontalAdvance(title) + 12,
                         line);
        p.fillRect(box, QColor(0, 0, 0, 170));
        p.setPen(QColor(235, 235, 235));
        p.drawText(box.adjusted(6, 0, 0, 0), Qt::AlignVCenter | Qt::AlignLeft, title);
        legendY += line;
    }
    for (const auto& s : view.seen) {
        const QPointF c = toView(s.centroid);
        const QColor colour = s.saturated ? QColor(255, 60, 60) : ledColour(s.led);
        p.setPen(QPen(colour, 2));
        p.setBrush(Qt::NoBrush);
        p.drawEllipse(c, 6, 6);
        p.drawLine(c - QPointF(11, 0), c - QPointF(4, 0));
        p.drawLine(c + QPointF(4, 0), c + QPointF(11, 0));
        const QString label = QStringLiteral("%1  (%2, %3) px%4")
                                  .arg(rosa::ledName(s.led))
                                  .arg(s.centroid.x, 0, 'f', 1)
                                  .arg(s.centroid.y, 0, 'f', 1)
                                  .arg(s.saturated ? tr("  saturated") : QString());
        const QRectF box(target.left() + 6, legendY, p.fontMetrics().horizontalAdvance(label) + 22,
                         line);
        p.fillRect(box, QColor(0, 0, 0, 170));
        p.setBrush(ledColour(s.led));
        p.setPen(Qt::NoPen);
        p.drawEllipse(QPointF(box.left() + 8, box.center().y()), 4, 4);
        p.setPen(colour);
        p.drawText(box.adjusted(16, 0, 0, 0), Qt::AlignVCenter | Qt::AlignLeft, label);
        legendY += line;
    }
    // Header: the camera, its source, its freshness.
    const auto& fresh = controller_->cameraFreshness(side_);
    QString head = name + "  ·  " + controller_->cameraChoice(side_).text();
    const bool stale = status.stale;
    const QString age =
        status.frameAge ? QString::fromStdString(formatAge(*status.frameAge)) : QStringLiteral("-");
    if (stale)
        head += tr("  ·  STALE (%1 old)").arg(age);
    else if (status.frameAge && *status.frameAge > fresh.limit())
        head += tr("  ·  frame %1 old (the tracker reads at its steps)").arg(age);
    p.setFont(font());
    const QRectF headBox(target.left(), target.top(), target.width(), p.fontMetrics().height() + 6);
    p.fillRect(headBox, QColor(0, 0, 0, 150));
    p.setPen(stale ? QColor(150, 150, 150) : QColor(235, 235, 235));
    p.drawText(headBox.adjusted(6, 0, -6, 0), Qt::AlignVCenter | Qt::AlignLeft, head);
    if (stale) {
        // Greyed, with a banner across the middle: this frame is not what the camera sees.
        p.fillRect(target, QColor(60, 60, 60, 140));
        QFont big = font();
        big.setBold(true);
        big.setPointSizeF(font().pointSizeF() * 1.3);
        p.setFont(big);
        const QString text = problem.isEmpty()
                                 ? tr("STALE: no frame for %1").arg(age)
                                 : tr("CAMERA LOST: last frame %1 old\n%2").arg(age, problem);
        const QRectF banner(target.left(), target.center().y() - p.fontMetrics().height() * 1.3,
                            target.width(), p.fontMetrics().height() * 2.6);
        p.fillRect(banner, problem.isEmpty() ? QColor(150, 110, 0, 220) : QColor(170, 20, 20, 220));
        banner_ = text;
        p.setPen(Qt::white);
        p.drawText(banner.adjusted(8, 0, -8, 0), Qt::AlignCenter | Qt::TextWordWrap, text);
        p.setFont(font());
    }
    if (!view.overlayNote.isEmpty()) {
        const QRectF note(target.left(), target.bottom() - 2 * p.fontMetrics().height() - 12,
                          target.width(), p.fontMetrics().height() + 4);
        p.fillRect(note, QColor(0, 0, 0, 150));
        p.setPen(QColor(230, 230, 230));
        p.drawText(note.adjusted(6, 0, -6, 0), Qt::AlignVCenter | Qt::AlignLeft, view.overlayNote);
    }
    if (view.saturated) {
        const QRectF warn(target.left(), target.bottom() - p.fontMetrics().height() - 8,
                          target.width(), p.fontMetrics().height() + 8);
        p.fillRect(warn, QColor(200, 30, 30, 200));
        p.setPen(Qt::white);
        p.drawText(warn, Qt::AlignCenter, tr("SATURATED LED (red): centroid fitted to the rim"));
    }
}

SiteMap::SiteMap(LedTrackerController* controller, QWidget* parent)
    : QWidget(parent), controller_(controller) {
    connect(controller, &LedTrackerController::fixAdded, this, QOverload<>::of(&QWidget::update));
    connect(controller, &LedTrackerController::odometryChanged, this,
            QOverload<>::of(&QWidget::update));
    connect(controller, &LedTrackerController::stepChanged, this,
            QOverload<>::of(&QWidget::update));
    connect(controller, &LedTrackerController::ptuMoved, this, QOverload<>::of(&QWidget::update));
    // The PTU lamp's state shows in the wedge too (dashed while not live).
    auto* tick = new QTimer(this);
    connect(tick, &QTimer::timeout, this, QOverload<>::of(&QWidget::update));
    tick->start(1000);
}

std::vector<MapLabel> layoutStopLabels(const std::vector<std::pair<int, QPointF>>& points,
                                       const QFontMetrics& metrics) {
    // Group the fixes within a label's height of a group's first fix.
    const double near = metrics.height();
    struct Group {
        QPointF anchor;
        std::vector<int> stops;
    };
    std::vector<Group> groups;
    for (const auto& [stop, at] : points) {
        auto it = std::find_if(groups.begin(), groups.end(), [&](const Group& g) {
            return std::hypot(g.anchor.x() - at.x(), g.anchor.y() - at.y()) < near;
        });
        if (it == groups.end())
            groups.push_back({at, {stop}});
        else
            it->stops.push_back(stop);
    }
    std::vector<MapLabel> out;
    for (Group& g : groups) {
        std::sort(g.stops.begin(), g.stops.end());
        g.stops.erase(std::unique(g.stops.begin(), g.stops.end()), g.stops.end());
        // Runs of consecutive stops as "a-b".
        QStringList parts;
        for (std::size_t i = 0; i < g.stops.size();) {
            std::size_t j = i;
            while (j + 1 < g.stops.size() && g.stops[j + 1] == g.stops[j] + 1)
                ++j;
            parts << (j > i + 1 ? QStringLiteral("%1-%2").arg(g.stops[i]).arg(g.stops[j])
                      : j == i  ? QString::number(g.stops[i])
                                : QStringLiteral("%1, %2").arg(g.stops[i]).arg(g.stops[j]));
            i = j + 1;
        }
        MapLabel label;
        label.text = parts.join(QStringLiteral(", "));
        label.anchor = g.anchor;
        const double w = metrics.horizontalAdvance(label.text) + 4, h = metrics.height();
        // Beside the fix, then further down until it overlaps no label placed before.
        QRectF box(g.anchor.x() + 6, g.anchor.y() - h, w, h);
        for (int tries = 0; tries < 200; ++tries) {
            const bool clear = std::none_of(
                out.begin(), out.end(), [&](const MapLabel& o) { return o.box.intersects(box); });
            if (clear)
                break;
            box.translate(0, h / 2);
        }
        label.box = box;
        out.push_back(label);
    }
    return out;
}

void SiteMap::paintEvent(QPaintEvent*) {
    QPainter p(this);
    p.setRenderHint(QPainter::Antialiasing);
    p.fillRect(rect(), QColor(246, 244, 238));
    constexpr double kTetherMm = 15000;  // rosad's default tether reach (docs/mobility.md)
    // The view: the lander, every fix and the odometry, at least 4 m around the lander.
    double reach = 4000;
    for (const auto& f : controller_->fixes())
        reach = std::max(reach, std::hypot(f.baseMm.x(), f.baseMm.y()) * 1.15);
    for (const auto& o : controller_->odometry())
        reach = std::max(reach, std::hypot(o.xMm, o.yMm) * 1.15);
    reach = std::min(reach, kTetherMm * 1.05);
    // Site frame, seen from above: "ahead of the lander" (-X) is up, +Y to the right.
    const double scale = std::min(width(), height()) / (2.0 * reach) * 0.95;
    const QPointF centre(width() / 2.0, height() * 0.62);
    const auto toView = [&](double x, double y) {
        return QPointF(centre.x() + y * scale, centre.y() + x * scale);
    };
    // Grid every metre.
    p.setPen(QPen(QColor(220, 216, 205), 1));
    const int metres = int(reach / 1000) + 1;
    for (int i = -metres; i <= metres; ++i) {
        p.drawLine(toView(i * 1000.0, -metres * 1000.0), toView(i * 1000.0, metres * 1000.0));
        p.drawLine(toView(-metres * 1000.0, i * 1000.0), toView(metres * 1000.0, i * 1000.0));
    }
    // The tether circle.
    p.setPen(QPen(QColor(180, 60, 60), 1.5, Qt::DashLine));
    p.drawEllipse(centre, kTetherMm * scale, kTetherMm * scale);
    // The cameras' field of view at the PTU's pan (pan 0 looks along -X, positive pan
    // turns counter-clockwise seen from above).
    const double hfov = controller_->trackerSettings().follow.hfovDeg;
    drawnPanDeg_ = controller_->panDeg();
    const double bearing = (180.0 + drawnPanDeg_) * M_PI / 180.0;
    const auto ptu = controller_->ptuStatus();
    const bool ptuLive = ptu.level == led_tracker_control::SourceStatus::Level::Live;
    QPainterPath wedge;
    wedge.moveTo(toView(0, 0));
    const double fovReach = reach * 1.5;
    for (int i = 0; i <= 20; ++i) {
        const double a = bearing + (i / 20.0 - 0.5) * hfov * M_PI / 180.0;
        wedge.lineTo(toView(fovReach * std::cos(a), fovReach * std::sin(a)));
    }
    wedge.closeSubpath();
    // Not live (the PTU lost, its position old): the last known pan, dashed and grey.
    p.setPen(ptuLive ? QPen(QColor(80, 140, 220, 160), 1)
                     : QPen(QColor(120, 120, 120, 200), 1.2, Qt::DashLine));
    p.setBrush(ptuLive ? QColor(80, 140, 220, 45) : QColor(140, 140, 140, 30));
    p.drawPath(wedge);
    // The odometry track (rosad's estimate).
    const auto& odo = controller_->odometry();
    if (!odo.isEmpty()) {
        QPainterPath track;
        track.moveTo(toView(odo.front().xMm, odo.front().yMm));
        for (const auto& o : odo)
            track.lineTo(toView(o.xMm, o.yMm));
        p.setBrush(Qt::NoBrush);
        p.setPen(QPen(QColor(120, 120, 120), 1.5, Qt::DotLine));
        p.drawPath(track);
        p.setBrush(QColor(120, 120, 120));
        for (const auto& o : odo)
            p.drawEllipse(toView(o.xMm, o.yMm), 2.5, 2.5);
    }
    // The fixes: the middle LED (the rover's position), numbered by stop.
    p.setFont(QFont(font().family(), int(font().pointSize() * 0.8)));
    std::vector<std::pair<int, QPointF>> stops;
    for (const auto& f : controller_->fixes()) {
        if (f.led != rosa::Led::Middle)
            continue;
        const QPointF c = toView(f.baseMm.x(), f.baseMm.y());
        p.setPen(QPen(QColor(20, 120, 40), 1.5));
        p.setBrush(QColor(60, 200, 90));
        p.drawEllipse(c, 4.5, 4.5);
        if (f.headingDeg) {
            const double h = *f.headingDeg * M_PI / 180;
            p.drawLine(c,
                       toView(f.baseMm.x() + 300 * std::cos(h), f.baseMm.y() + 300 * std::sin(h)));
        }
        stops.emplace_back(f.stop, c);
    }
    drawnLabels_ = layoutStopLabels(stops, p.fontMetrics());
    for (const MapLabel& l : drawnLabels_) {
        p.setPen(QColor(30, 30, 30));
        p.drawText(l.box, Qt::AlignLeft | Qt::AlignVCenter, l.text);
        if (std::abs(l.box.top() + l.box.height() - l.anchor.y()) > l.box.height()) {
            p.setPen(QPen(QColor(30, 30, 30, 120), 0.8));
            p.drawLine(l.anchor, QPointF(l.box.left(), l.box.center().y()));
        }
    }
    // The lander.
    p.setPen(QPen(QColor(40, 40, 40), 1.5));
    p.setBrush(QColor(250, 200, 60));
    p.drawRect(QRectF(centre - QPointF(7, 7), QSizeF(14, 14)));
    p.setPen(QColor(40, 40, 40));
    p.setFont(font());
    // Title and legend wrap onto a second line rather than being cut in a narrow map.
    p.drawText(QRectF(6, 4, width() - 12, 40), Qt::AlignLeft | Qt::AlignTop | Qt::TextWordWrap,
               ptuLive ? tr("Site map · ahead of the lander up · grid 1 m")
                       : tr("Site map · view at the last known pan (PTU: %1)").arg(ptu.text));
    p.drawText(
        QRectF(6, height() - 42, width() - 12, 40),
        Qt::AlignLeft | Qt::AlignBottom | Qt::TextWordWrap,
        tr("■ lander ● fix ┈ odometry ◠ view ╌ tether %1 m").arg(kTetherMm / 1000, 0, 'f', 0));
}

}  // namespace rosa::led_tracker
