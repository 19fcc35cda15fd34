# The datasets suite: real HDF5 files in temporary folders, h5py via Debian's python3,
# videos read back with OpenCV and ffprobe.
alvinn_add_test(datasets_test
  SOURCES episode_file_test.cpp hdf5_global_heap_test.cpp h5py_test.cpp manifest_test.cpp minari_export_test.cpp
    training_data_test.cpp
    video_test.cpp
  LIBS alvinn::datasets nlohmann_json::nlohmann_json)
if(TARGET HDF5::HDF5)
  target_link_libraries(datasets_test PRIVATE HDF5::HDF5)
else()
  target_include_directories(datasets_test SYSTEM PRIVATE ${HDF5_C_INCLUDE_DIRS})
  target_link_libraries(datasets_test PRIVATE ${HDF5_C_LIBRARIES})
endif()
