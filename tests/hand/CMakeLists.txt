fvg_add_test(NAME hand_test SOURCES hand_test.cpp DEPS fvg_hand)
