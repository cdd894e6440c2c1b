/* status.c - names of status codes, and the build's configuration check. */
#include "handpose.h"

const char *hp_strerror(int status)
{
    switch (status) {
    case HP_OK: return "success";
    case HP_NO_HAND: return "no hand: no region large enough in the frame";
    case HP_ERR_NULL: return "a required pointer is NULL";
    case HP_ERR_SIZE: return "invalid width or height (zero, negative, or odd where even is required)";
    case HP_ERR_STRIDE: return "stride smaller than one row";
    case HP_ERR_TOO_LARGE: return "frame larger than the configured maximum";
    case HP_ERR_ALIGN: return "buffer not 8-byte aligned";
    case HP_ERR_BUFFER: return "buffer smaller than required";
    case HP_ERR_FORMAT: return "unknown pixel format, or method not valid for it";
    case HP_ERR_PARAM: return "parameter out of range";
    case HP_NO_MATCH: return "no match: every database entry was dropped by the P1/P2 rules";
    case HP_ERR_DB_MAGIC: return "not a libhandpose database (bad magic)";
    case HP_ERR_DB_VERSION: return "database format version not supported";
    case HP_ERR_DB_TRUNCATED: return "database truncated: shorter than its header says";
    case HP_ERR_DB_CORRUPT: return "database corrupt: header or sections inconsistent";
    case HP_ERR_DB_CRC: return "database checksum mismatch";
    case HP_ERR_RECORDING: return "the calibration recording cannot be fitted";
    case HP_ERR_CONFIG: return "the program was compiled against other hp_config.h values than the library";
    case HP_ERR_DB_SETTINGS: return "feature settings contradict the database's";
    default: return "unknown status code";
    }
}

int hp_config_check(unsigned long signature)
{
    return signature == HP_CONFIG_SIGNATURE ? HP_OK : HP_ERR_CONFIG;
}
