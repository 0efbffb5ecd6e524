bsvr_test(NAME scene_tests
          SOURCES TargetsTest.cpp SceneTest.cpp
          LIBS bsvr_scene bsvr_io)
