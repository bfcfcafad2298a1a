rosa_test(NAME hub_codec SOURCES codec_test.cpp LINK rosa::hub LABELS hub)
rosa_test(NAME hub_server SOURCES server_test.cpp LINK rosa::hub LABELS hub TIMEOUT 60)
