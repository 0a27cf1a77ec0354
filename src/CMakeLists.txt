# The library, layer by layer from the bottom (docs/architecture.md): each layer links only the
# ones below it.
#   common      text, field lists and their visitors, field errors     (nothing)
#   numerics    ODE solvers, SIMD lanes, sin/cos                        (Eigen)
#   model       robot parameters, state, the equations of motion
#   drive       DC motors and the voltage-driven plant
#   linear      linearisation, state space, transfer functions, LQR/ZOH/placement
#   estimation  IMU and encoders, pitch filters, the state estimator
#   control     the feedback laws and references
#   sim         the simulation specs, open and closed loop, runs in SIMD lanes
#   analysis    comparing runs
# The numerical core above needs Eigen alone. Then the file formats and tools:
#   scenario    scenario files (TOML: toml++)
#   io          run folders, JSON summaries (nlohmann-json)
#   sweep       parameter sweeps, region of attraction
#   report      HTML report and figures (esbuild bundle, librsvg)
add_subdirectory(common)
add_subdirectory(numerics)
add_subdirectory(model)
add_subdirectory(drive)
add_subdirectory(linear)
add_subdirectory(estimation)
add_subdirectory(control)
add_subdirectory(sim)
add_subdirectory(analysis)
if(NOT TWIP_CORE_ONLY)
  add_subdirectory(scenario)
  add_subdirectory(io)
  add_subdirectory(sweep)
  if(TWIP_BUILD_APPS)
    add_subdirectory(report)
  endif()
endif()
