# Slurm runs: the coordinator-side StepExecutor (explica run --slurm) that submits steps as Slurm
# jobs and job arrays, and the task a job runs on a node (explica slurm-task).  Slurm is driven
# through its commands (sbatch, squeue, scontrol, scancel), as Snakemake's and Nextflow's Slurm
# executors do: no library to link, and the cluster's own client configuration applies.
file(GLOB EXPLICA_SLURM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(explica_slurm STATIC ${EXPLICA_SLURM_SOURCES})
target_link_libraries(explica_slurm PRIVATE explica_warnings nlohmann_json::nlohmann_json PUBLIC explica_pipelines fmt::fmt)
target_include_directories(explica_slurm PUBLIC ${PROJECT_SOURCE_DIR})
