# model/: the head model in three parts, each its own library. Knows nothing of Embree, images,
# datasets or recipes.
#   head/        hm_, fm_: import, model file, evaluation G, labels, the 478 landmarks
#   hair/        hr_: strand representation, scalp, styles, generation (uses head/ for hr_hm only)
#   appearance/  ap_: skin, eye, teeth and lip textures T
add_subdirectory(head)
add_subdirectory(hair)
add_subdirectory(appearance)
