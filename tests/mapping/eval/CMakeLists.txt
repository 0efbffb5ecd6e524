bsvr_test(NAME mapping_eval_tests
  SOURCES TrajectoryEvalTest.cpp MapEvalTest.cpp
  LIBS bsvr_mapping_eval bsvr_io)
