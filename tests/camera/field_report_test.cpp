// `rosa mission --field`'s report says which world it ran in and what that world was.
#include "rosa/mission/mission.h"

#include <gtest/gtest.h>

#include "rosa/testing/thesis_calibration.h"

using namespace rosa;

TEST(FieldReport, AFieldMissionsReportSaysFieldAndListsTheEffectsAndTheDraw) {
    mission::MissionOptions options;
    options.route = mission::routeByName("short");
    options.calibration = rosa::testing::thesisCalibration();
    mission::MissionResult result;
    result.route = "short";
    EXPECT_EQ(mission::toJson(result, options)["mode"], "nominal");
    EXPECT_TRUE(mission::toJson(result, options)["field"].is_null());

    options.field = scene::FieldEffects{};
    options.field->seed = 3;
    options.field->set("dropped_frames", false);
    const nlohmann::json doc = mission::toJson(result, options);
    EXPECT_EQ(doc["mode"], "field");
    EXPECT_EQ(doc["field"]["seed"], 3);
    EXPECT_EQ(doc["field"]["effects"].size(), 10u);
    EXPECT_EQ(doc["field"]["sizes"]["camera_intrinsics"]["ox_sigma_px"], 4.12);
    EXPECT_FALSE(doc["field"]["sizes"].contains("dropped_frames"));
    // What was drawn is the world's own draw from the file and the effects.
    const scene::FieldWorld w = scene::drawFieldWorld(options.calibration, *options.field);
    EXPECT_EQ(doc["field"]["drawn"], scene::toJson(w)["drawn"]);
    EXPECT_NE(doc["field"]["drawn"]["ptu_encoder_zero_deg"][0], 0.0);
}
