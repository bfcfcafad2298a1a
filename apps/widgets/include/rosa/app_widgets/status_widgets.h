#pragma once
// What every ROSA window shows the same way (docs/operator/): a coloured connection lamp,
// values greyed with their age once stale, and a stop key that always works. The states
// come from the QtCore controllers; these widgets only show them.

#include <QLabel>
#include <QObject>
#include <QWidget>

#include <functional>
#include <optional>

#include "rosa/core/clock.h"

namespace rosa::app_widgets {

// A round lamp: grey off, amber on the way (connecting, not linked), green live, red
// not responding or failed. Its tooltip says why.
class ConnectionLamp : public QWidget {
    Q_OBJECT
  public:
    enum class State { Off, Waiting, Live, Alarm };
    Q_ENUM(State)

    explicit ConnectionLamp(QWidget* parent = nullptr);
    void setState(State state, const QString& why = {});
    State state() const { return state_; }
    static QColor colour(State state);
    QSize sizeHint() const override { return {18, 18}; }

  protected:
    void paintEvent(QPaintEvent* event) override;

  private:
    State state_ = State::Off;
};

// Shows `text` on `label`; when `staleAge` is set the text is greyed and says how old it
// is ("12.0 mm  (3.2 s old)"). The label's property "stale" says which, for tests.
void showValue(QLabel* label, const QString& text, std::optional<Duration> staleAge);

// Esc in any widget of `scope`'s window (or of the whole application when `scope` is
// null) calls `stop`, before any widget can take the key: a focused spin box, an open
// combo box or a dialog never swallows it. Held keys (auto-repeat) act once.
class StopKey : public QObject {
    Q_OBJECT
  public:
    StopKey(QWidget* scope, std::function<void()> stop, QObject* parent = nullptr);
    ~StopKey() override;

  protected:
    bool eventFilter(QObject* watched, QEvent* event) override;

  private:
    QWidget* scope_;
    std::function<void()> stop_;
};

}  // namespace rosa::app_widgets
