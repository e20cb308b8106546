# Measured slip (kinematic models vs pose) and the association of distant map evidence with the
# slip measured when the rover drives over a cell (training examples without human labels).
add_library(slipnav_slip STATIC Kinematics.cpp SlipEstimator.cpp TrainingAssociator.cpp)
target_link_libraries(slipnav_slip PUBLIC slipnav_framework Eigen3::Eigen)

slipnav_add_gtest(NAME test_slip SOURCES test_slip_estimator.cpp test_training_associator.cpp
  LIBS slipnav_slip slipnav_counting_alloc LABELS "unit;noheap")
