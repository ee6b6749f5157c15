# Suites of this area (twinbench_test(name source)).
twinbench_test(view_selection_test core/model/view_selection_test.cpp)
twinbench_test(metaview_test core/model/metaview_test.cpp)
