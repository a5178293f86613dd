# rpk::recognition: 3D vector-pair recognition and 6-DoF pose for bin picking (thesis seed 003).
rpk_add_module(recognition
  SOURCES
    vector_pair_descriptor.cpp
    vector_pair_training.cpp
    vector_pair_model_file.cpp
    vector_pair_detector.cpp
    pose_error.cpp
    internal/pose_clustering.cpp
    internal/bin_structure.cpp
    internal/scene_preparation.cpp
    internal/hypothesis_refinement.cpp
    internal/detection_selection.cpp
    internal/explained_points.cpp
    internal/rotation_symmetry.cpp
    internal/axis_seeds.cpp
    internal/range_image.cpp
    internal/outline_evidence.cpp
    hypothesis_verification.cpp
    bin_evaluation.cpp
    ppf_feature.cpp
    ppf_training.cpp
    ppf_model_file.cpp
    ppf_detector.cpp
    grf_dominant_normals.cpp grf_patches.cpp grf_training.cpp grf_detector.cpp grf_switching.cpp
  PUBLIC_DEPS rpk_core rpk_search rpk_features rpk_registration rpk_sim)
