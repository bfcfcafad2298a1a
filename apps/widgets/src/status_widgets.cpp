#include "rosa/app_widgets/status_widgets.h"

#include <QApplication>
#include <QKeyEvent>
#include <QPainter>

#include "rosa/core/freshness.h"

namespace rosa::app_widgets {

ConnectionLamp::ConnectionLamp(QWidget* parent) : QWidget(parent) {
    setFixedSize(18, 18);
    setObjectName("connectionLamp");
}

QColor ConnectionLamp::colour(State state) {
    switch (state) {
        case State::Off:
            return {158, 158, 158};
        case State::Waiting:
            return {240, 160, 0};
        case State::Live:
            return {46, 157, 58};
        case State::Alarm:
            return {211, 47, 47};
    }
    return {};
}

void ConnectionLamp::setState(State state, const QString& why) {
    setToolTip(why);
    if (state == state_)
        return;
    state_ = state;
    update();
}

void ConnectionLamp::paintEvent(QPaintEvent*) {
    QPainter p(this);
    p.setRenderHint(QPainter::Antialiasing);
    p.setPen(QPen(QColor(60, 60, 60), 1));
    p.setBrush(colour(state_));
    p.drawEllipse(QRectF(rect()).adjusted(1.5, 1.5, -1.5, -1.5));
}

void showValue(QLabel* label, const QString& text, std::optional<Duration> staleAge) {
    if (staleAge) {
        label->setText(
            QString("%1  (%2 old)").arg(text, QString::fromStdString(formatAge(*staleAge))));
        label->setStyleSheet("color: #9a9a9a;");
    } else {
        label->setText(text);
        label->setStyleSheet(QString());
    }
    label->setProperty("stale", staleAge.has_value());
}

StopKey::StopKey(QWidget* scope, std::function<void()> stop, QObject* parent)
    : QObject(parent), scope_(scope), stop_(std::move(stop)) {
    qApp->installEventFilter(this);
}

StopKey::~StopKey() {
    if (qApp)
        qApp->removeEventFilter(this);
}

bool StopKey::eventFilter(QObject* watched, QEvent* event) {
    if (event->type() != QEvent::ShortcutOverride && event->type() != QEvent::KeyPress)
        return false;
    auto* key = static_cast<QKeyEvent*>(event);
    if (key->key() != Qt::Key_Escape || key->modifiers() != Qt::NoModifier)
        return false;
    if (scope_) {
        // A key reaches the window (QWindow) and then its focus widget: act on the widget,
        // when it is in the scope's window or in a dialog of it.
        auto* widget = qobject_cast<QWidget*>(watched);
        QWidget* window = widget ? widget->window() : nullptr;
        while (window && window != scope_->window())
            window = window->parentWidget() ? window->parentWidget()->window() : nullptr;
        if (!window)
            return false;
    } else if (!watched->isWidgetType()) {
        return false;
    }
    if (event->type() == QEvent::KeyPress && !key->isAutoRepeat())
        stop_();
    event->accept();
    return true;  // Esc means stop here, never "close the dialog"
}

}  // namespace rosa::app_widgets
