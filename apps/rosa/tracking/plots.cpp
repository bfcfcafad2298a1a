#include "plots.h"

#include <QApplication>
#include <QBuffer>
#include <QColor>
#include <QtCharts/QChart>
#include <QtCharts/QChartView>
#include <QtCharts/QLineSeries>
#include <QtCharts/QScatterSeries>
#include <QtCharts/QValueAxis>

#include <cstdlib>
#include <memory>

#include "rosa/core/atomic_file.h"

namespace rosa::cli {

namespace {

using namespace QtCharts;

QValueAxis* axis(const QString& title, double lo, double hi) {
    auto* a = new QValueAxis;
    a->setTitleText(title);
    a->setRange(lo, hi);
    a->applyNiceNumbers();
    return a;
}

// Axes on the chart, every series drawn against them.
void addAxes(QChart* chart, QValueAxis* x, QValueAxis* y) {
    chart->addAxis(x, Qt::AlignBottom);
    chart->addAxis(y, Qt::AlignLeft);
    for (QAbstractSeries* series : chart->series()) {
        series->attachAxis(x);
        series->attachAxis(y);
    }
}

void save(QChart* chart, const std::filesystem::path& file) {
    QChartView view(chart);
    view.setRenderHint(QPainter::Antialiasing);
    view.resize(900, 640);
    const QPixmap pixmap = view.grab();
    QByteArray bytes;
    QBuffer buffer(&bytes);
    buffer.open(QIODevice::WriteOnly);
    pixmap.save(&buffer, "PNG");
    rosa::writeFileAtomically(
        file, std::string_view(bytes.constData(), static_cast<std::size_t>(bytes.size())));
}

QChart* topDown(const mission::MissionResult& r) {
    auto* chart = new QChart;
    chart->setTitle(QString("Route %1 from above (site frame)").arg(r.route.c_str()));
    auto* truth = new QScatterSeries;
    truth->setName("true (simulator)");
    truth->setMarkerSize(14);
    truth->setColor(QColor(0, 0, 0, 0));
    truth->setBorderColor(QColor(30, 90, 200));
    auto* estimate = new QScatterSeries;
    estimate->setName("stereo fix");
    estimate->setMarkerShape(QScatterSeries::MarkerShapeRectangle);
    estimate->setMarkerSize(6);
    estimate->setColor(QColor(200, 30, 30));
    estimate->setBorderColor(QColor(200, 30, 30));
    auto* lander = new QScatterSeries;
    lander->setName("lander");
    lander->setMarkerSize(14);
    lander->append(0, 0);
    double lo = -1000, hi = 1000;
    for (const auto& s : r.stops) {
        truth->append(s.trueBaseMm.x() / 1000, s.trueBaseMm.y() / 1000);
        lo = std::min({lo, s.trueBaseMm.x(), s.trueBaseMm.y()});
        hi = std::max({hi, s.trueBaseMm.x(), s.trueBaseMm.y()});
        if (s.estimatedBaseMm)
            estimate->append(s.estimatedBaseMm->x() / 1000, s.estimatedBaseMm->y() / 1000);
    }
    for (QAbstractSeries* series : std::initializer_list<QAbstractSeries*>{truth, estimate, lander})
        chart->addSeries(series);
    QValueAxis* x = axis("x (m)", lo / 1000 - 1, hi / 1000 + 1);
    QValueAxis* y = axis("y (m)", lo / 1000 - 1, hi / 1000 + 1);
    addAxes(chart, x, y);
    return chart;
}

QChart* errorVsRange(const mission::MissionResult& r) {
    auto* chart = new QChart;
    chart->setTitle("Position error against range (thesis Figures 62-63)");
    auto* percent = new QLineSeries;
    percent->setName("error, % of range");
    auto* limit = new QLineSeries;
    limit->setName("target 0.5 %");
    double maxRange = 1, maxPercent = 0.6;
    for (const auto& s : r.stops) {
        if (!s.estimatedBaseMm || s.rangeMm <= 0)
            continue;
        const double p = 100 * s.errorMm / s.rangeMm;
        percent->append(s.rangeMm / 1000, p);
        maxRange = std::max(maxRange, s.rangeMm / 1000);
        maxPercent = std::max(maxPercent, p * 1.1);
    }
    limit->append(0, 0.5);
    limit->append(maxRange + 1, 0.5);
    chart->addSeries(percent);
    chart->addSeries(limit);
    QValueAxis* x = axis("range (m)", 0, maxRange + 1);
    QValueAxis* y = axis("error (% of range)", 0, maxPercent);
    addAxes(chart, x, y);
    return chart;
}

QChart* panTilt(const mission::MissionResult& r) {
    auto* chart = new QChart;
    chart->setTitle("Pan and tilt along the route (thesis Figures 76-77)");
    auto* pan = new QLineSeries;
    pan->setName("pan (deg)");
    auto* tilt = new QLineSeries;
    tilt->setName("tilt (deg)");
    double lo = -10, hi = 10;
    for (const auto& s : r.stops) {
        pan->append(s.index, s.record.after.panDeg);
        tilt->append(s.index, s.record.after.tiltDeg);
        lo = std::min({lo, s.record.after.panDeg, s.record.after.tiltDeg});
        hi = std::max({hi, s.record.after.panDeg, s.record.after.tiltDeg});
    }
    chart->addSeries(pan);
    chart->addSeries(tilt);
    QValueAxis* x = axis("stop", 0, static_cast<double>(r.stops.size()) + 1);
    QValueAxis* y = axis("degrees", lo - 5, hi + 5);
    addAxes(chart, x, y);
    return chart;
}

}  // namespace

std::vector<std::string> writeMissionPlots(const std::filesystem::path& dir,
                                           const mission::MissionResult& result) {
    // The CLI has no window: draw offscreen unless a display was asked for.
    if (!std::getenv("QT_QPA_PLATFORM"))
        setenv("QT_QPA_PLATFORM", "offscreen", 0);
    std::unique_ptr<QApplication> app;
    if (!QApplication::instance()) {
        static int argc = 1;
        static char name[] = "rosa";
        static char* argv[] = {name, nullptr};
        app = std::make_unique<QApplication>(argc, argv);
    }
    save(topDown(result), dir / "top-down.png");
    save(errorVsRange(result), dir / "error-vs-range.png");
    save(panTilt(result), dir / "pan-tilt.png");
    return {"top-down.png", "error-vs-range.png", "pan-tilt.png"};
}

}  // namespace rosa::cli
