#include "rosa/serial/scripted_stream.h"

#include <utility>

namespace rosa::serial {

void ScriptedStream::write(std::string_view bytes) {
    std::lock_guard lock(mutex_);
    if (failed_)
        throw LinkLostError("scripted stream: link lost");
    output_.append(bytes);
    if (responder_)
        input_ += responder_(bytes);
    changed_.notify_all();
}

std::string ScriptedStream::read(std::size_t maxBytes, std::chrono::milliseconds timeout) {
    std::unique_lock lock(mutex_);
    changed_.wait_for(lock, timeout, [&] { return failed_ || !input_.empty(); });
    if (failed_)
        throw LinkLostError("scripted stream: link lost");
    std::string out = input_.substr(0, maxBytes);
    input_.erase(0, out.size());
    return out;
}

void ScriptedStream::discardInput() {
    std::lock_guard lock(mutex_);
    input_.clear();
}

void ScriptedStream::feed(std::string_view bytes) {
    std::lock_guard lock(mutex_);
    input_.append(bytes);
    changed_.notify_all();
}

void ScriptedStream::setResponder(Responder responder) {
    std::lock_guard lock(mutex_);
    responder_ = std::move(responder);
}

std::string ScriptedStream::written() const {
    std::lock_guard lock(mutex_);
    return output_;
}

std::string ScriptedStream::takeWritten() {
    std::lock_guard lock(mutex_);
    return std::exchange(output_, {});
}

void ScriptedStream::failLink(bool failed) {
    std::lock_guard lock(mutex_);
    failed_ = failed;
    changed_.notify_all();
}

}  // namespace rosa::serial
