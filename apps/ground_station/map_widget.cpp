#include "map_widget.h"

#include <QFontMetrics>
#include <QPainter>
#include <QPainterPath>

#include <algorithm>
#include <cmath>

namespace rosa::ground_station {

MapWidget::MapWidget(const Controller& controller, QWidget* parent)
    : QWidget(parent), controller_(controller) {
    setMinimumSize(280, 280);  // room for the status and the last message on 800 px
    setObjectName("map");
}

void MapWidget::setWholeTether(bool whole) {
    wholeTether_ = whole;
    update();
}

void MapWidget::paintEvent(QPaintEvent*) {
    QPainter p(this);
    p.setRenderHint(QPainter::Antialiasing);
    p.fillRect(rect(), QColor(250, 248, 240));

    const auto fence = controller_.geofence();
    const QPointF lander(fence.centre_x_mm, fence.centre_y_mm);
    // The region to show, in mm.
    QRectF region;
    auto include = [&](QPointF q) {
        region = region.isNull() ? QRectF(q, QSizeF(1, 1)) : region.united(QRectF(q, QSizeF(1, 1)));
    };
    if (wholeTether_) {
        include(lander - QPointF(fence.reach_mm, fence.reach_mm));
        include(lander + QPointF(fence.reach_mm, fence.reach_mm));
    } else {
        include(lander);
        for (const auto& segment : controller_.track())
            for (const QPointF& q : segment)
                include(q);
        for (const StereoFix& f : controller_.fixes())
            include(f.at);
        if (const auto& s = controller_.status())
            include({s->pose.x_mm, s->pose.y_mm});
        if (auto t = controller_.target())
            include(*t);
        const double margin = 800;
        region.adjust(-margin, -margin, margin, margin);
        const double minSide = 3000;
        if (region.width() < minSide)
            region.adjust(-(minSide - region.width()) / 2, 0, (minSide - region.width()) / 2, 0);
        if (region.height() < minSide)
            region.adjust(0, -(minSide - region.height()) / 2, 0, (minSide - region.height()) / 2);
    }
    const double scale =
        std::min((width() - 20) / region.width(), (height() - 20) / region.height());
    const QPointF centre = region.center();
    auto toScreen = [&](QPointF w) {
        return QPointF(width() / 2.0 + (w.x() - centre.x()) * scale,
                       height() / 2.0 - (w.y() - centre.y()) * scale);
    };

    // Grid: 1 m (or 5 m when zoomed out).
    const double step = scale * 1000 < 12 ? 5000 : 1000;
    p.setPen(QPen(QColor(225, 222, 210), 1));
    const double x0 = std::floor((centre.x() - width() / 2.0 / scale) / step) * step;
    const double y0 = std::floor((centre.y() - height() / 2.0 / scale) / step) * step;
    for (double x = x0; x < centre.x() + width() / 2.0 / scale; x += step)
        p.drawLine(toScreen({x, y0 - step}), toScreen({x, centre.y() + height() / scale}));
    for (double y = y0; y < centre.y() + height() / 2.0 / scale; y += step)
        p.drawLine(toScreen({x0 - step, y}), toScreen({centre.x() + width() / scale, y}));

    // Tether reach.
    p.setPen(QPen(QColor(200, 60, 40), 2, Qt::DashLine));
    p.setBrush(Qt::NoBrush);
    const QPointF c = toScreen(lander);
    p.drawEllipse(c, fence.reach_mm * scale, fence.reach_mm * scale);
    // Lander.
    p.setPen(QPen(Qt::black, 1));
    p.setBrush(QColor(90, 90, 90));
    p.drawRect(QRectF(c - QPointF(6, 6), QSizeF(12, 12)));
    p.drawText(c + QPointF(9, -8), "lander");

    // Target of modes 6 and 7.
    const auto& status = controller_.status();
    if (auto t = controller_.target()) {
        const QPointF s = toScreen(*t);
        p.setPen(QPen(QColor(20, 150, 60), 2));
        p.setBrush(Qt::NoBrush);
        p.drawLine(s + QPointF(-8, -8), s + QPointF(8, 8));
        p.drawLine(s + QPointF(-8, 8), s + QPointF(8, -8));
        p.drawEllipse(s, 10, 10);
        p.drawText(s + QPointF(12, -10), "target");
        if (status) {
            p.setPen(QPen(QColor(20, 150, 60), 1, Qt::DotLine));
            p.drawLine(toScreen({status->pose.x_mm, status->pose.y_mm}), s);
        }
    }

    // The rover: its footprint (340 mm between the tracks, ~400 mm long), heading arrow.
    // Grey and hollow when its status is stale: it was there, it may not be any more.
    const bool stale = controller_.staleStatusAge().has_value();
    if (status) {
        p.save();
        p.translate(toScreen({status->pose.x_mm, status->pose.y_mm}));
        p.rotate(-mobility::radToDeg(status->pose.heading_rad));  // screen y points down
        const double len = std::max(400 * scale, 14.0), wid = std::max(340 * scale, 11.0);
        p.setPen(QPen(stale ? QColor(120, 120, 120) : QColor(Qt::black), 1,
                      stale ? Qt::DashLine : Qt::SolidLine));
        p.setBrush(stale ? QColor(200, 200, 200, 120) : QColor(230, 160, 30));
        p.drawRect(QRectF(-len / 2, -wid / 2, len, wid));
        p.setPen(QPen(stale ? QColor(130, 130, 130) : QColor(180, 20, 20), 3));
        p.drawLine(QPointF(0, 0), QPointF(len, 0));
        p.drawLine(QPointF(len, 0), QPointF(len - 6, -5));
        p.drawLine(QPointF(len, 0), QPointF(len - 6, 5));
        p.restore();
    }

    // Track, over the rover so that it never hides under the footprint.
    // Each segment alone: no line joins the points on either side of a gap.
    p.setPen(QPen(QColor(40, 90, 200), 2));
    p.setBrush(Qt::NoBrush);
    for (const auto& segment : controller_.track()) {
        if (segment.size() < 2)
            continue;
        QPainterPath path(toScreen(segment.front()));
        for (const QPointF& q : segment)
            path.lineTo(toScreen(q));
        p.drawPath(path);
    }

    // Stereo fixes from the lander: magenta diamonds, apart from the odometry track, drawn
    // last so that neither the rover standing on them nor its track hides them.
    p.setPen(QPen(QColor(150, 20, 150), 1.5));
    p.setBrush(QColor(210, 40, 210));
    auto diamond = [&](QPointF at, double r) {
        const QPointF pts[] = {at + QPointF(0, -r), at + QPointF(r, 0), at + QPointF(0, r),
                               at + QPointF(-r, 0)};
        p.drawPolygon(pts, 4);
    };
    for (const StereoFix& f : controller_.fixes())
        diamond(toScreen(f.at), 6);

    // Scale bar and legend.
    p.setPen(QPen(Qt::black, 2));
    const double bar = step * scale;
    p.drawLine(QPointF(12, height() - 14), QPointF(12 + bar, height() - 14));
    p.drawText(QPointF(16 + bar, height() - 10), step >= 5000 ? "5 m" : "1 m");
    p.setPen(Qt::darkGray);
    p.drawText(QPointF(12, 18),
               QString("tether reach %1 m  (X right, Y up)").arg(fence.reach_mm / 1000.0));

    // Legend, top right.
    const QFontMetrics fm(font());
    const QString entries[] = {"odometry track", "stereo fix (lander)", "rover", "target"};
    int textWidth = 0;
    for (const QString& e : entries)
        textWidth = std::max(textWidth, fm.horizontalAdvance(e));
    const double lineH = fm.height() + 4;
    const QRectF box(width() - textWidth - 48, 8, textWidth + 40, lineH * 4 + 8);
    p.setPen(QPen(QColor(180, 180, 170), 1));
    p.setBrush(QColor(255, 255, 255, 220));
    p.drawRect(box);
    auto row = [&](int i) { return QPointF(box.left() + 16, box.top() + 4 + lineH * (i + 0.5)); };
    p.setPen(QPen(QColor(40, 90, 200), 2));
    p.drawLine(row(0) - QPointF(8, 0), row(0) + QPointF(8, 0));
    p.setPen(QPen(QColor(150, 20, 150), 1.5));
    p.setBrush(QColor(210, 40, 210));
    diamond(row(1), 6);
    p.setPen(QPen(Qt::black, 1));
    p.setBrush(QColor(230, 160, 30));
    p.drawRect(QRectF(row(2) - QPointF(7, 5), QSizeF(14, 10)));
    p.setPen(QPen(QColor(20, 150, 60), 2));
    p.drawLine(row(3) + QPointF(-5, -5), row(3) + QPointF(5, 5));
    p.drawLine(row(3) + QPointF(-5, 5), row(3) + QPointF(5, -5));
    p.setPen(Qt::black);
    for (int i = 0; i < 4; ++i)
        p.drawText(row(i) + QPointF(16, fm.ascent() / 2.0 - 1), entries[i]);
}

}  // namespace rosa::ground_station
