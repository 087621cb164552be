# physics.cmake: the physics checks that settle and push real beds for
# minutes under the sanitizers are labelled noasan, so the asan preset
# (which excludes that label) stays within CI time.  The code they run (fill,
# growth, coarse graining, observer) is under ASan in the smaller tests:
# engine_test_checkpoint_growth, _resume, _snapshot, engine_test_cg_*,
# engine_test_observer_analyse.
foreach(t engine_test_fill engine_test_observe_run)
  if(TEST ${t})
    set_tests_properties(${t} PROPERTIES LABELS "engine;noasan")
  endif()
endforeach()
