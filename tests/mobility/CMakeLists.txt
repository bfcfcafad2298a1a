rosa_test(NAME mobility
  SOURCES kinematics_test.cpp modes_test.cpp safety_test.cpp can_frames_test.cpp
          limits_test.cpp fix_age_test.cpp fix_gate_test.cpp
  LINK rosa::mobility
  LABELS mobility)
