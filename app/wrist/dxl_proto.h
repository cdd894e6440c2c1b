/* dxl_proto.h - Dynamixel Protocol 2.0 packets (ROBOTIS e-Manual,
 * "Protocol 2.0"): pure encoding and decoding, no I/O.
 *
 * Instruction packet: FF FF FD 00, id, length (u16: the bytes after it,
 * CRC included), instruction, parameters, CRC-16 (polynomial 0x8005, MSB
 * first, initial 0, over everything before it). Byte stuffing: wherever
 * FF FF FD appears in the packet up to an instruction or parameter byte
 * FD, another FD follows that byte (the length counts it, the CRC covers
 * it), so no header can appear inside a packet. Status packets come back
 * with instruction 0x55, an error byte (bit 7: the servo's Hardware Error
 * Status is set; bits 0-6: what was wrong with the instruction) and their
 * data. Multi-byte values are little-endian. */
#ifndef WR_DXL_PROTO_H
#define WR_DXL_PROTO_H

#include <stddef.h>
#include <stdint.h>

#define WR_DXL_BROADCAST 0xfe
#define WR_DXL_MAX_ID 252
#define WR_DXL_MAX_PACKET 512            /* bytes, stuffing included: 16 servos' sync write is 94 */

enum {
    WR_DXL_PING = 0x01, WR_DXL_READ = 0x02, WR_DXL_WRITE = 0x03, WR_DXL_REBOOT = 0x08,
    WR_DXL_STATUS = 0x55, WR_DXL_SYNC_READ = 0x82, WR_DXL_SYNC_WRITE = 0x83
};

/* The X series' control table (XC330, XL330, XM430, ...): the addresses hp_wrist uses. */
enum {
    WR_DXL_OPERATING_MODE = 11,          /* 1 byte */
    WR_DXL_TORQUE_ENABLE = 64,           /* 1 byte */
    WR_DXL_HARDWARE_ERROR = 70,          /* 1 byte: bit 0 input voltage, 2 overheating, 3 encoder,
                                            4 electrical shock, 5 overload */
    WR_DXL_PROFILE_VELOCITY = 112,       /* 4 bytes, 0.229 rpm */
    WR_DXL_GOAL_POSITION = 116,          /* 4 bytes, 4096 a turn */
    WR_DXL_PRESENT_POSITION = 132,       /* 4 bytes */
    WR_DXL_PRESENT_TEMPERATURE = 146     /* 1 byte, degrees C */
};

/* CRC-16 of n bytes, continuing from crc (0 to start). */
uint16_t wr_dxl_crc(uint16_t crc, const uint8_t *p, size_t n);

/* An instruction packet into out (cap bytes): id, instruction and n
 * parameter bytes, stuffed, with its CRC. The packet's length, or 0 when
 * it does not fit. */
size_t wr_dxl_packet(uint8_t *out, size_t cap, uint8_t id, uint8_t instruction, const uint8_t *param, size_t n);

/* Sync Write: addr, len bytes for each of n servos (ids[k], data + k * len). */
size_t wr_dxl_sync_write(uint8_t *out, size_t cap, uint16_t addr, uint16_t len, const uint8_t *ids, int n,
                         const uint8_t *data);

/* Sync Read: addr, len bytes from each of n servos (they answer in that order). */
size_t wr_dxl_sync_read(uint8_t *out, size_t cap, uint16_t addr, uint16_t len, const uint8_t *ids, int n);

/* Read / Write one servo. */
size_t wr_dxl_read(uint8_t *out, size_t cap, uint8_t id, uint16_t addr, uint16_t len);
size_t wr_dxl_write(uint8_t *out, size_t cap, uint8_t id, uint16_t addr, const uint8_t *data, uint16_t len);

typedef struct {
    uint8_t id, error;
    uint16_t n;                          /* data bytes (stuffing removed) */
    uint8_t data[WR_DXL_MAX_PACKET];
} wr_dxl_status;

/* Find the next status packet in buf[0..len): 1 one decoded into *st,
 * *used the bytes it and anything before its header took; 0 none complete
 * yet (*used: bytes that can be dropped, never a header's start); -1 a
 * packet with a bad CRC or length (*used past its header: the caller
 * counts it and reads on). */
int wr_dxl_parse_status(const uint8_t *buf, size_t len, wr_dxl_status *st, size_t *used);

/* 32-bit little-endian value at p. */
int32_t wr_dxl_i32(const uint8_t *p);

#endif
