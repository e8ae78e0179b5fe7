# Plain data types shared by every layer: Image, Action, CanFrame, time.
add_library(erm_hal_types STATIC action.cpp can_frame.cpp)
erm_target_defaults(erm_hal_types)
