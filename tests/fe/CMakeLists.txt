# Tests of the nonlinear FE reference (issue 4). fe_scenes.cpp loads the paper's problems from scenes/.
# Release-build times: unit < 1 s, integration ~3 s, slow ~5 s (sanitizer builds: ~20x).
flexkane_test(fe_model_test unit SOURCES fe_model_test.cpp LIBS flexkane_fe)
flexkane_test(fe_validation_test unit SOURCES fe_validation_test.cpp LIBS flexkane_fe)
flexkane_test(fe_dynamics_test integration SOURCES fe_dynamics_test.cpp fe_scenes.cpp LIBS flexkane_fe)
flexkane_test(fe_paper_test integration SOURCES fe_paper_test.cpp fe_scenes.cpp LIBS flexkane_fe)
flexkane_test(fe_paper_slow_test slow SOURCES fe_paper_slow_test.cpp fe_scenes.cpp LIBS flexkane_fe)
