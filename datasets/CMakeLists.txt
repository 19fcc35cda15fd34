# alvinn_datasets: episode files (HDF5), dataset folders with manifests, training input,
# and video export. Depends on no other alvinn library (see ../shared/DESIGN.md).
add_library(alvinn_datasets STATIC
  compose_ahead.cpp
  episode.cpp
  episode_file.cpp
  h264_writer.cpp
  hdf5_global_heap.cpp
  hdf5_writer.cpp
  manifest.cpp
  minari_export.cpp
  training_data.cpp
  video_composer.cpp
  video_export.cpp
)
add_library(alvinn::datasets ALIAS alvinn_datasets)
alvinn_target_defaults(alvinn_datasets)
# OpenCV is PUBLIC: the video API hands out cv::Mat / cv::Size.
target_link_libraries(alvinn_datasets PUBLIC alvinn::common ${OpenCV_LIBS}
  PRIVATE nlohmann_json::nlohmann_json)
# FFmpeg (libx264 with a preset) only in h264_writer.cpp; linked PRIVATE.
target_link_libraries(alvinn_datasets PRIVATE PkgConfig::FFMPEG Threads::Threads)
# HDF5 only in hdf5_writer.cpp, episode_file.cpp and minari_export.cpp (hdf5_global_heap.cpp
# reads the bytes itself); linked PRIVATE.
if(TARGET HDF5::HDF5)
  target_link_libraries(alvinn_datasets PRIVATE HDF5::HDF5)
else()
  target_include_directories(alvinn_datasets SYSTEM PRIVATE ${HDF5_C_INCLUDE_DIRS})
  target_link_libraries(alvinn_datasets PRIVATE ${HDF5_C_LIBRARIES})
endif()
