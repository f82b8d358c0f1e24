/* Compiled as strict C99 so a C++-only construct in lidarwx_c.h breaks the build. */
#include "lidarwx/lidarwx_c.h"
#include "lidarwx/lidarwx_task.h"

/* C99 has no static_assert: a negative array size fails instead. */
typedef char lidarwx_sensor_t_is_big_enough[sizeof(lidarwx_sensor_t) >= LIDARWX_SENSOR_STORAGE_SIZE
                                                ? 1
                                                : -1];
typedef char
    lidarwx_task_t_is_big_enough[sizeof(lidarwx_task_t) >= LIDARWX_TASK_STORAGE_SIZE ? 1 : -1];
