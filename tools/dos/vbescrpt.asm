; VBESCRPT.COM: runs a vesaray BIOS script on the machine it runs on.
;
; Usage:  VBESCRPT [SCRIPT [RESULT]]     (defaults SCRIPT.BIN, RESULT.BIN)
;
; The script is a sequence of 12-byte records (little-endian)
;     op: u8, flags: u8, a: u16, b: u16, c: u16, d: u16, e: u16
; ending with a record whose op is 0. The format is documented in
; docs/bios-script.md and in the rustdoc of vesaray::vesa::script; the
; result file this program writes is the concatenation of each record's
; result, in order:
;   op 1  INT 10h, AX=a BX=b CX=c DX=d, ES:DI = a zero-filled 4096-byte
;         buffer + e; result AX BX CX DX after the call, then the first
;         256 (flags 1) or 512 (flags 2) bytes of the buffer
;   op 2  out a, low byte of b          op 3  in a -> 1 byte
;   op 4  out a, b (out dx, ax)         op 5  byte [a:b] = low byte of c
;   op 6  byte [a:b] -> 1 byte          op 7  rep stosb a:b, c bytes of d
;   op 8  sum of c bytes from a:b (lodsb, in order) -> u32
;
; It restores text mode (INT 10h AX=0003h) at the end. On an error it
; prints "VBESCRPT: ..." naming the record, deletes the result file and
; exits with errorlevel 2 (1 for a file error).
;
; 8086 instructions only, DOS 2.0 file calls; assemble with
;     nasm -f bin -o VBESCRPT.COM vbescrpt.asm

        cpu     8086
        org     100h

BUF_PARAS       equ     100h            ; the 4096-byte INT 10h buffer
OUT_LIMIT       equ     0F000h          ; flush the output buffer beyond this

start:
        cld
        ; Segments after the program: the INT 10h buffer, then 64 KiB of
        ; output buffer.
        mov     ax, cs
        add     ax, 1000h
        mov     [bufseg], ax
        add     ax, BUF_PARAS
        mov     [outseg], ax
        add     ax, 1000h
        cmp     ax, [2]                 ; PSP: first segment past our memory
        jbe     .memory_ok
        mov     dx, msg_memory
        jmp     fail_file
.memory_ok:
        ; Command line: up to two names.
        mov     si, 81h
        mov     di, script_name
        call    take_name
        mov     di, result_name
        call    take_name

        mov     ax, 3D00h               ; open the script, read-only
        mov     dx, script_name
        int     21h
        jnc     .opened
        mov     dx, msg_open
        jmp     fail_file
.opened:
        mov     [hin], ax
        mov     ah, 3Ch                 ; create the result file
        xor     cx, cx
        mov     dx, result_name
        int     21h
        jnc     .created
        mov     dx, msg_create
        jmp     fail_file
.created:
        mov     [hout], ax
        mov     byte [created], 1

next_record:
        mov     ah, 3Fh
        mov     bx, [hin]
        mov     cx, 12
        mov     dx, rec
        int     21h
        jnc     .read_ok
        mov     dx, msg_read
        jmp     fail_file
.read_ok:
        add     word [recno], 1
        cmp     ax, 0
        jne     .not_eof
        mov     dx, msg_no_end
        jmp     fail_record
.not_eof:
        cmp     ax, 12
        je      .whole
        mov     dx, msg_truncated
        jmp     fail_record
.whole:
        mov     bl, [rec]
        cmp     bl, 0
        je      finish
        cmp     bl, 8
        jbe     .known
        mov     dx, msg_op
        jmp     fail_record
.known:
        ; flags: 0, 1 or 2 for op 1, 0 for the others.
        mov     al, [rec + 1]
        cmp     bl, 1
        jne     .flags_zero
        cmp     al, 2
        jbe     .flags_ok
        jmp     .bad_flags
.flags_zero:
        cmp     al, 0
        je      .flags_ok
.bad_flags:
        mov     dx, msg_flags
        jmp     fail_record
.flags_ok:
        xor     bh, bh
        shl     bx, 1
        jmp     [op_table + bx - 2]

finish:
        call    flush
        mov     ah, 3Eh
        mov     bx, [hout]
        int     21h
        mov     ah, 3Eh
        mov     bx, [hin]
        int     21h
        mov     ax, 0003h
        int     10h
        mov     ax, 4C00h
        int     21h

; ---- the operations ---------------------------------------------------

op_int10:
        mov     es, [bufseg]
        xor     di, di
        mov     cx, 2048
        xor     ax, ax
        rep     stosw
        mov     ax, [rec + 2]
        mov     bx, [rec + 4]
        mov     cx, [rec + 6]
        mov     dx, [rec + 8]
        mov     di, [rec + 10]
        push    ds
        push    bp
        push    si
        mov     es, [bufseg]
        int     10h
        pop     si
        pop     bp
        pop     ds
        cld
        mov     [res], ax
        mov     [res + 2], bx
        mov     [res + 4], cx
        mov     [res + 6], dx
        mov     si, res
        mov     dx, ds
        mov     cx, 8
        call    emit
        mov     al, [rec + 1]
        mov     cx, 256
        cmp     al, 1
        je      .dump
        mov     cx, 512
        cmp     al, 2
        jne     .done
.dump:
        xor     si, si
        mov     dx, [bufseg]
        call    emit
.done:
        jmp     next_record

op_out_byte:
        mov     dx, [rec + 2]
        mov     al, [rec + 4]
        out     dx, al
        jmp     next_record

op_in_byte:
        mov     dx, [rec + 2]
        in      al, dx
        mov     [res], al
        mov     cx, 1
        jmp     emit_res

op_out_word:
        mov     dx, [rec + 2]
        mov     ax, [rec + 4]
        out     dx, ax
        jmp     next_record

op_write_byte:
        mov     es, [rec + 2]
        mov     bx, [rec + 4]
        mov     al, [rec + 6]
        mov     [es:bx], al
        jmp     next_record

op_read_byte:
        mov     es, [rec + 2]
        mov     bx, [rec + 4]
        mov     al, [es:bx]
        mov     [res], al
        mov     cx, 1
        jmp     emit_res

op_fill:
        mov     es, [rec + 2]
        mov     di, [rec + 4]
        mov     cx, [rec + 6]
        mov     al, [rec + 8]
        rep     stosb
        jmp     next_record

op_sum:
        mov     ax, [rec + 2]
        mov     si, [rec + 4]
        mov     cx, [rec + 6]
        xor     bx, bx                  ; low word of the sum
        xor     dx, dx                  ; high word
        push    ds
        mov     ds, ax
        jcxz    .summed
.next:
        lodsb
        xor     ah, ah
        add     bx, ax
        adc     dx, 0
        loop    .next
.summed:
        pop     ds
        mov     [res], bx
        mov     [res + 2], dx
        mov     cx, 4
        ; fall through

; Emits CX bytes of res and reads the next record.
emit_res:
        mov     si, res
        mov     dx, ds
        call    emit
        jmp     next_record

; ---- output -----------------------------------------------------------

; Appends CX bytes (at most 4096) from DX:SI to the output buffer.
emit:
        mov     ax, [outptr]
        add     ax, cx
        cmp     ax, OUT_LIMIT
        jbe     .room
        push    cx
        push    dx
        push    si
        call    flush
        pop     si
        pop     dx
        pop     cx
.room:
        mov     es, [outseg]
        mov     di, [outptr]
        add     [outptr], cx
        push    ds
        mov     ds, dx
        rep     movsb
        pop     ds
        ret

; Writes the output buffer to the result file.
flush:
        mov     cx, [outptr]
        jcxz    .empty
        mov     ah, 40h
        mov     bx, [hout]
        push    ds
        mov     ds, [outseg]
        xor     dx, dx
        int     21h
        pop     ds
        jc      .failed
        cmp     ax, [outptr]
        jne     .failed
        mov     word [outptr], 0
.empty:
        ret
.failed:
        mov     dx, msg_write
        jmp     fail_file

; ---- command line -----------------------------------------------------

; Copies the next blank-separated word at SI (command tail) to DI as an
; ASCIIZ name; leaves DI's default when there is none.
take_name:
.skip:
        mov     al, [si]
        cmp     al, ' '
        je      .blank
        cmp     al, 9
        jne     .word
.blank:
        inc     si
        jmp     .skip
.word:
        cmp     al, 13
        je      .none
        mov     cx, 79
.copy:
        mov     [di], al
        inc     di
        inc     si
        mov     al, [si]
        cmp     al, ' '
        je      .end
        cmp     al, 9
        je      .end
        cmp     al, 13
        je      .end
        loop    .copy
.end:
        mov     byte [di], 0
.none:
        ret

; ---- errors -----------------------------------------------------------

; DX: message ("$"-terminated) about the current record.
fail_record:
        push    dx
        mov     dx, msg_prefix
        mov     ah, 9
        int     21h
        mov     dx, msg_record
        mov     ah, 9
        int     21h
        mov     ax, [recno]
        call    print_decimal
        mov     dx, msg_colon
        mov     ah, 9
        int     21h
        pop     dx
        mov     ah, 9
        int     21h
        mov     al, 2
        jmp     quit

; DX: message about a file.
fail_file:
        push    dx
        mov     dx, msg_prefix
        mov     ah, 9
        int     21h
        pop     dx
        mov     ah, 9
        int     21h
        mov     al, 1
        ; fall through

; Deletes a half-written result, restores text mode, exits with AL.
quit:
        push    ax
        cmp     byte [created], 0
        je      .no_file
        mov     ah, 3Eh
        mov     bx, [hout]
        int     21h
        mov     ah, 41h
        mov     dx, result_name
        int     21h
.no_file:
        mov     ax, 0003h
        int     10h
        pop     ax
        mov     ah, 4Ch
        int     21h

; Prints AX in decimal.
print_decimal:
        mov     bx, 10
        xor     cx, cx
.divide:
        xor     dx, dx
        div     bx
        push    dx
        inc     cx
        test    ax, ax
        jnz     .divide
.digit:
        pop     dx
        add     dl, '0'
        mov     ah, 2
        int     21h
        loop    .digit
        ret

; ---- data -------------------------------------------------------------

op_table:
        dw      op_int10, op_out_byte, op_in_byte, op_out_word
        dw      op_write_byte, op_read_byte, op_fill, op_sum

msg_prefix      db      'VBESCRPT: $'
msg_record      db      'record $'
msg_colon       db      ': $'
msg_memory      db      'not enough memory', 13, 10, '$'
msg_open        db      'cannot open the script', 13, 10, '$'
msg_create      db      'cannot create the result file', 13, 10, '$'
msg_read        db      'cannot read the script', 13, 10, '$'
msg_write       db      'cannot write the result file', 13, 10, '$'
msg_no_end      db      'the script ends without an end record (op 0)', 13, 10, '$'
msg_truncated   db      'truncated record (fewer than 12 bytes)', 13, 10, '$'
msg_op          db      'unknown op', 13, 10, '$'
msg_flags       db      'bad flags', 13, 10, '$'

script_name     db      'SCRIPT.BIN', 0
                times   80 - ($ - script_name) db 0
result_name     db      'RESULT.BIN', 0
                times   80 - ($ - result_name) db 0

recno           dw      0
outptr          dw      0
created         db      0
hin             dw      0
hout            dw      0
bufseg          dw      0
outseg          dw      0
res             times   8 db 0
rec             times   12 db 0
