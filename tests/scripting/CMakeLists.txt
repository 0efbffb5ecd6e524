bsvr_test(NAME scripting_tests
  SOURCES SandboxTest.cpp BehaviourTest.cpp TimelineTest.cpp
  LIBS bsvr_scripting)
