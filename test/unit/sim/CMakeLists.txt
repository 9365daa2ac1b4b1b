naostack_test(test_sim_world SOURCES test_world.cpp LIBS naostack_sim_world LABELS unit TIMEOUT 60)
naostack_test(test_sim_render SOURCES test_render.cpp LIBS naostack_sim_render LABELS unit TIMEOUT 120)
naostack_test(test_sim_app SOURCES test_sim_app.cpp LIBS naostack_sim_app LABELS unit TIMEOUT 60)
naostack_test(test_sim_render_no_alloc SOURCES test_render_no_alloc.cpp LIBS naostack_sim_render LABELS unit TIMEOUT 60)
