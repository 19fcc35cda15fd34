# alvinn_saliency: which pixels of a camera frame moved a model's steering (occlusion and
# central differences), as a heat map for `alvinn video --saliency`. Uses nets (forward
# passes) and datasets (the video's saliency hook), nothing of drive/.
add_library(alvinn_saliency STATIC saliency.cpp)
add_library(alvinn::saliency ALIAS alvinn_saliency)
alvinn_target_defaults(alvinn_saliency)
target_link_libraries(alvinn_saliency PUBLIC alvinn::common alvinn::nets alvinn::datasets)
