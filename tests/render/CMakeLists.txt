bsvr_test(NAME render_tests
  SOURCES RendererTest.cpp CameraTest.cpp ContextTest.cpp SceneTest.cpp
  LIBS bsvr_render bsvr_io)
# The fire/smoke effects need nothing but the renderer, so they build without engine/io.
bsvr_test(NAME render_fx_tests
  SOURCES EffectsTest.cpp
  LIBS bsvr_render)
