# Libraries depend downward only: core <- artifact, cli <- dem, body, frames <- granular, workflow.
add_subdirectory(core)
add_subdirectory(artifact)
add_subdirectory(cli)
add_subdirectory(dem)
add_subdirectory(body)
add_subdirectory(workflow)
add_subdirectory(frames)
add_subdirectory(granular)
