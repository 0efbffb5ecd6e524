bsvr_test(NAME render_tests
  SOURCES RendererTest.cpp CameraTest.cpp ContextTest.cpp SceneTest.cpp
  LIBS bsvr_render bsvr_io)
