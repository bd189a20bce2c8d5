# Stability sweeps (issue 6; paper Figs. 11-13). Coarse grids: the three executables take well
# under a minute together on 2 cores.
flexkane_test(test_stability_unit unit SOURCES test_stability_unit.cpp LIBS flexkane_stability)
flexkane_test(test_stability_sweep integration SOURCES test_stability_sweep.cpp LIBS flexkane_stability)
flexkane_test(test_stability_cli integration SOURCES test_stability_cli.cpp LIBS flexkane_stability)
target_compile_definitions(test_stability_cli PRIVATE FLEXKANE_EXE="$<TARGET_FILE:flexkane>")
add_dependencies(test_stability_cli flexkane)
# The spin-up plane (issue 16): a 2 x 2 corner of (Omega_s, T_s), three methods per cell.
if(TARGET flexkane_fe)
  flexkane_test(test_spinup_plane integration SOURCES test_spinup_plane.cpp LIBS flexkane_stability)
endif()
