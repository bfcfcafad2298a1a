#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "rosa/capture/capture_set.h"
#include "rosa/core/atomic_file.h"
#include "rosa/mission/mission.h"

#include <spdlog/spdlog.h>

namespace rosa::mission {

using nlohmann::json;

namespace {

double round2(double v) {
    return std::round(v * 100.0) / 100.0;
}
json vec(const Eigen::Vector3d& v) {
    return {round2(v.x()), round2(v.y()), round2(v.z())};
}

json timingsJson(const tracking::StopTimings& t, double floorS) {
    return {{"compute_ms",
             {{"detection", round2(t.detectionMs)},
              {"triangulation", round2(t.localizationMs)},
              {"planning", round2(t.planningMs)},
              {"total", round2(t.computeMs())}}},
            {"wall_s",
             {{"led_switching", round2(t.ledSwitchingS)},
              {"frames", round2(t.framesS)},
              {"ptu_travel", round2(t.ptuTravelS)},
              {"total", round2(t.wallS)},
              {"physical_floor", round2(floorS)}}},
            {"frames_used", t.framesUsed},
            {"frames_dropped_stale", t.framesDropped},
            {"led_commands", t.ledCommands},
            {"led_line_bytes", t.ledLineBytes}};
}

std::string csvField(const std::string& s) {
    if (s.find_first_of(",\"\n") == std::string::npos)
        return s;
    std::string out = "\"";
    for (char c : s)
        out += c == '"' ? std::string("\"\"") : std::string(1, c);
    return out + "\"";
}

}  // namespace

json toJson(const MissionResult& result, const MissionOptions& options) {
    json stops = json::array();
    double computeTotal = 0, wallTotal = 0, floorTotal = 0;
    for (const StopReport& s : result.stops) {
        const tracking::StopRecord& r = s.record;
        json j{{"index", s.index},
               {"label", s.label},
               {"planned_mm", {round2(s.plannedXMm), round2(s.plannedYMm)}},
               {"true_base_mm", vec(s.trueBaseMm)},
               {"range_mm", round2(s.rangeMm)},
               {"pan_deg", round2(r.after.panDeg)},
               {"tilt_deg", round2(r.after.tiltDeg)},
               {"drive", s.drive},
               {"follow",
                {{"steps", r.followSteps},
                 {"pan_before_deg", round2(r.before.panDeg)},
                 {"tilt_before_deg", round2(r.before.tiltDeg)},
                 {"pan_move_deg", round2(r.panMoveDeg)},
                 {"tilt_move_deg", round2(r.tiltMoveDeg)}}},
               {"timing", timingsJson(r.timings, s.floorS)}};
        if (r.middleBefore)
            j["follow"]["middle_left_before_px"] = {round2(r.middleBefore->x),
                                                    round2(r.middleBefore->y)};
        if (r.leftAfter)
            j["follow"]["middle_left_after_px"] = {round2(r.leftAfter->x), round2(r.leftAfter->y)};
        if (r.rightAfter)
            j["follow"]["middle_right_after_px"] = {round2(r.rightAfter->x),
                                                    round2(r.rightAfter->y)};
        if (!r.limit.empty())
            j["follow"]["limit"] = r.limit;
        if (s.estimatedBaseMm) {
            j["estimated_base_mm"] = vec(*s.estimatedBaseMm);
            j["error_mm"] = round2(s.errorMm);
            j["error_percent_of_range"] = round2(100.0 * s.errorMm / s.rangeMm);
            j["localization"] = stereo::toJson(r.localization);
        } else {
            j["error"] = r.error;
        }
        if (s.trueHeadingDeg)
            j["true_heading_deg"] = round2(*s.trueHeadingDeg);
        if (s.estimatedHeadingDeg)
            j["estimated_heading_deg"] = round2(*s.estimatedHeadingDeg);
        json brightness = json::object();
        for (const auto& [led, level] : r.brightness)
            brightness[rosa::ledName(led)] = level;
        j["brightness"] = brightness;
        computeTotal += r.timings.computeMs();
        wallTotal += r.timings.wallS;
        floorTotal += s.floorS;
        stops.push_back(j);
    }
    return {{"format", "rosa-mission-report/1"},
            {"mode", options.field ? "field" : "nominal"},
            // The world is drawn deterministically from the file and the effects: what was
            // drawn is that draw again (cheap: no rendering).
            {"field", options.field ? scene::toJson(scene::drawFieldWorld(options.calibration,
                                                                          *options.field))
                                    : json(nullptr)},
            {"route", result.route},
            {"description", options.route.description},
            {"stops", stops},
            {"summary",
             {{"stops", result.stops.size()},
              {"localized", result.localized()},
              {"worst_error_percent_of_range", round2(result.worstErrorPercent())},
              {"compute_ms_total", round2(computeTotal)},
              {"tracking_wall_s_total", round2(wallTotal)},
              {"physical_floor_s_total", round2(floorTotal)},
              {"wall_over_floor", floorTotal > 0 ? round2(wallTotal / floorTotal) : 0.0},
              {"mission_wall_s", round2(result.wallS)}}},
            {"settings",
             {{"camera_fps", options.cameraFps},
              {"exposures", options.tracker.exposures},
              {"cruise_mm_s", options.cruiseMmS},
              {"hfov_deg", options.tracker.follow.hfovDeg},
              {"vfov_deg", options.tracker.follow.vfovDeg},
              {"one_step_per_stop", options.tracker.oneStepPerStop},
              {"seed", options.seed}}}};
}

namespace {

std::string stopsCsv(const MissionResult& result) {
    std::ostringstream csv;
    csv << "index,label,true_x_mm,true_y_mm,true_z_mm,est_x_mm,est_y_mm,est_z_mm,error_mm,"
           "range_mm,error_percent,pan_deg,tilt_deg,follow_steps,compute_ms,wall_s,floor_s,"
           "error\n";
    csv << std::fixed << std::setprecision(2);
    for (const StopReport& s : result.stops) {
        csv << s.index << "," << csvField(s.label) << "," << s.trueBaseMm.x() << ","
            << s.trueBaseMm.y() << "," << s.trueBaseMm.z() << ",";
        if (s.estimatedBaseMm) {
            csv << s.estimatedBaseMm->x() << "," << s.estimatedBaseMm->y() << ","
                << s.estimatedBaseMm->z() << "," << s.errorMm << ",";
        } else {
            csv << ",,,,";
        }
        csv << s.rangeMm << "," << (s.estimatedBaseMm ? 100 * s.errorMm / s.rangeMm : 0.0) << ","
            << s.record.after.panDeg << "," << s.record.after.tiltDeg << "," << s.record.followSteps
            << "," << s.record.timings.computeMs() << "," << s.record.timings.wallS << ","
            << s.floorS << "," << csvField(s.record.ok ? "" : s.record.error) << "\n";
    }
    return csv.str();
}

std::string summaryHtml(const std::filesystem::path& dir, const MissionResult& result,
                        const MissionOptions& options, const json& doc) {
    namespace fs = std::filesystem;
    const json& sum = doc["summary"];
    std::ostringstream html;
    html << "<!doctype html><html><head><meta charset=\"utf-8\"><title>ROSA mission: "
         << result.route << "</title><style>body{font-family:sans-serif;margin:2em}"
         << "table{border-collapse:collapse}td,th{border:1px solid #999;padding:2px 6px;"
         << "text-align:right}th{background:#eee}.bad{color:#b00}</style></head><body>";
    html << "<h1>Mission " << result.route << "</h1><p>" << options.route.description << "</p>";
    html << "<p>" << sum["localized"] << " of " << sum["stops"] << " stops localized; worst error "
         << sum["worst_error_percent_of_range"] << " % of range (target 0.5 %). Compute "
         << sum["compute_ms_total"] << " ms in all; tracking wall time "
         << sum["tracking_wall_s_total"] << " s against a physical floor of "
         << sum["physical_floor_s_total"] << " s (" << sum["wall_over_floor"] << "x).</p>";
    for (const char* png : {"top-down.png", "error-vs-range.png", "pan-tilt.png"}) {
        if (fs::exists(dir / png))
            html << "<img src=\"" << png << "\" style=\"max-width:32%\">";
    }
    html << "<table><tr><th>stop</th><th>true x, y, z (mm)</th><th>estimated (mm)</th>"
         << "<th>error (mm)</th><th>range (m)</th><th>%</th><th>pan</th><th>tilt</th>"
         << "<th>steps</th><th>compute (ms)</th><th>wall (s)</th><th>floor (s)</th></tr>";
    html << std::fixed << std::setprecision(1);
    for (const StopReport& s : result.stops) {
        html << "<tr><td>" << s.label << "</td><td>" << s.trueBaseMm.x() << ", " << s.trueBaseMm.y()
             << ", " << s.trueBaseMm.z() << "</td>";
        if (s.estimatedBaseMm) {
            html << "<td>" << s.estimatedBaseMm->x() << ", " << s.estimatedBaseMm->y() << ", "
                 << s.estimatedBaseMm->z() << "</td><td>" << s.errorMm << "</td>";
        } else {
            html << "<td class=\"bad\" colspan=2>" << s.record.error << "</td>";
        }
        html << "<td>" << s.rangeMm / 1000 << "</td><td>"
             << (s.estimatedBaseMm ? 100 * s.errorMm / s.rangeMm : 0.0) << "</td><td>"
             << s.record.after.panDeg << "</td><td>" << s.record.after.tiltDeg << "</td><td>"
             << s.record.followSteps << "</td><td>" << s.record.timings.computeMs() << "</td><td>"
             << s.record.timings.wallS << "</td><td>" << s.floorS << "</td></tr>";
    }
    html << "</table></body></html>\n";
    return html.str();
}

std::string stopSetName(int index) {
    std::ostringstream name;
    name << "stops/stop-" << std::setw(2) << std::setfill('0') << index;
    return name.str();
}

}  // namespace

ReportWriter::ReportWriter(std::filesystem::path dir, MissionOptions options)
    : dir_(std::move(dir)), options_(std::move(options)) {
    namespace fs = std::filesystem;
    std::error_code ec;
    if (fs::exists(dir_, ec) && !fs::is_empty(dir_, ec))
        throw std::runtime_error("report folder " + dir_.string() +
                                 " exists and is not empty: a report is never overwritten; choose "
                                 "another");
    fs::create_directories(dir_, ec);
    if (ec || !fs::is_directory(dir_, ec))
        throw std::runtime_error("cannot create the report folder " + dir_.string() + ": " +
                                 (ec ? ec.message() : std::string("not a folder")) +
                                 "; nothing was run");
    sofar_.route = options_.route.name;
    try {
        rosa::writeFileAtomically(dir_ / "report.json", document(sofar_, false).dump(2) + "\n",
                                  rosa::Overwrite::Replace);
    } catch (const std::exception& e) {
        throw std::runtime_error("cannot write into the report folder " + dir_.string() + ": " +
                                 e.what() + "; nothing was run");
    }
}

bool ReportWriter::write(const std::string& name, const std::string& bytes, bool record) {
    try {
        rosa::writeFileAtomically(dir_ / name, bytes, rosa::Overwrite::Replace);
        return true;
    } catch (const std::exception& e) {
        if (record)
            noteUnwritten(name, e.what());
        else
            spdlog::warn("report: {} not updated: {}", name, e.what());
        return false;
    }
}

void ReportWriter::noteUnwritten(const std::string& file, const std::string& why) {
    unwritten_.push_back(file + ": " + why);
}

json ReportWriter::document(const MissionResult& result, bool complete) const {
    json doc = toJson(result, options_);
    doc["complete"] = complete;
    doc["unwritten"] = unwritten_;
    doc["capture_sets"] = captureSets_;
    if (!result.failure.empty())
        doc["failure"] = result.failure;
    return doc;
}

void ReportWriter::addStop(const StopReport& stop) {
    sofar_.stops.push_back(stop);
    if (options_.recordCaptureSets && !stop.record.captureSet.images.empty()) {
        capture::CaptureSet set = stop.record.captureSet;
        set.manifest.truth = json{{"true_base_mm", vec(stop.trueBaseMm)},
                                  {"source", "rosa mission (simulated world)"}};
        const std::string name = stopSetName(stop.index);
        try {
            capture::writeCaptureSet(dir_ / name, set);
            captureSets_.push_back(name);
        } catch (const std::exception& e) {
            noteUnwritten(name, e.what());
        }
    }
    // The stops so far: what a run that ends here leaves. Only the last report.json counts
    // towards "complete"; one of these that fails is said in the log.
    write("report.json", document(sofar_, false).dump(2) + "\n", false);
}

bool ReportWriter::finish(const MissionResult& result) {
    complete_ = false;
    const json doc = document(result, false);
    bool ok = write("stops.csv", stopsCsv(result));
    ok = write("summary.html", summaryHtml(dir_, result, options_, doc)) && ok;
    // The last file written; "complete" only when everything before it was.
    const bool all = ok && unwritten_.empty();
    if (write("report.json", document(result, all).dump(2) + "\n"))
        complete_ = all;
    return complete_;
}

void writeReport(const std::filesystem::path& dir, const MissionResult& result,
                 const MissionOptions& options) {
    ReportWriter writer(dir, options);
    for (const StopReport& s : result.stops)
        writer.addStop(s);
    if (!writer.finish(result)) {
        std::string what;
        for (const auto& u : writer.unwritten())
            what += (what.empty() ? "" : "; ") + u;
        throw std::runtime_error("the report in " + dir.string() + " is incomplete: " + what);
    }
}

}  // namespace rosa::mission
