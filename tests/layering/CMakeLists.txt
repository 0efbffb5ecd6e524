bsvr_test(NAME layering_tests SOURCES LayeringTest.cpp LIBS bsvr_core)
